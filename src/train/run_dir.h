// The run directory: its layout, and the files the trainer writes there (config.yaml,
// metrics.csv, episodes.csv, status.yaml, timing.yaml, log.txt, checkpoints/). Torch-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "config/schema.h"
#include "train/run_lock.h"

namespace caerl::train {

// the default run directory: runs/<experiment>/<env>__<algo>__s<seed>
std::string default_run_dir(const config::RunConfig& cfg, const std::string& root = "runs");
// <run_dir>/config.yaml; throws naming run_dir when it does not exist or holds no config.yaml
std::string run_config_path(const std::string& run_dir);
// the checkpoint of a run directory that `--resume` continues from
std::string latest_checkpoint_path(const std::string& run_dir);

// "" when run_dir holds no run yet or a run of cfg (train.total_steps aside); else why not,
// naming run_dir/config.yaml and the first differing setting; `who` names where cfg comes from
// ("sweep": "... than the sweep's (run: 'tau: 0.005', sweep: 'tau: 0.01')")
std::string config_conflict(const std::string& run_dir, const config::RunConfig& cfg, const std::string& who = "sweep");

// The rule for training cfg into run_dir (`caerl train CONFIG --out DIR`, and so every sweep
// run): the directory is created and locked (held until the returned lock goes), then a
// directory with a checkpoint resumes, and one without starts over only if it holds nothing that
// would be lost: no run of another config (an unreadable config.yaml counts as another), no
// results without a config.yaml, no finished run, no unreadable status.yaml. Anything else
// throws caerl::Error naming the directory and what to do.
struct OpenedRunDir {
  RunDirLock lock;
  bool resume = false;
};
OpenedRunDir open_run_dir(const std::string& run_dir, const config::RunConfig& cfg);

// metrics.csv: one row per evaluation. Its columns, in order (the header line joins them with
// commas); readers find a column by these names
namespace metrics_column {
inline constexpr const char* kStep = "step";
inline constexpr const char* kEvalReturnMean = "eval/return_mean";
inline constexpr const char* kEvalReturnStd = "eval/return_std";
inline constexpr const char* kEvalLengthMean = "eval/length_mean";
inline constexpr const char* kEpisodes = "train/episodes";
inline constexpr const char* kEpisodeReturnMean = "train/episode_return_mean";
inline constexpr const char* kCriticLoss = "train/critic_loss";
inline constexpr const char* kActorLoss = "train/actor_loss";
inline constexpr const char* kQMean = "train/q_mean";
inline constexpr const char* kUpdates = "train/updates";
inline constexpr const char* kEvalPrefix = "eval/";  // every eval/* cell is a finite number
}  // namespace metrics_column
struct MetricsRow {
  std::int64_t step = 0;
  double eval_return_mean = 0.0, eval_return_std = 0.0, eval_length_mean = 0.0;
  std::int64_t episodes = 0;  // training episodes finished so far
  // means since the previous row (NaN, written as an empty cell: none in that span)
  double episode_return_mean = 0.0, critic_loss = 0.0, actor_loss = 0.0, q_mean = 0.0;
  std::int64_t updates = 0;  // the algorithm's updates so far
};
std::string metrics_header();
void write_metrics_row(std::FILE* f, const MetricsRow& r);

// episodes.csv: one row per training episode
namespace episodes_column {
inline constexpr const char* kStep = "step";  // the step the episode ended at
inline constexpr const char* kEpisode = "episode";
inline constexpr const char* kReturn = "return";
inline constexpr const char* kLength = "length";
inline constexpr const char* kTerminated = "terminated";  // 1: a terminal state, 0: the time limit
}  // namespace episodes_column
struct EpisodeRow {
  std::int64_t step = 0, episode = 0;
  double ret = 0.0;
  int length = 0;
  bool terminated = false;
};
std::string episodes_header();
void write_episode_row(std::FILE* f, const EpisodeRow& r);

// a CSV file that can be truncated back to a checkpoint's byte offset on resume
class CsvFile {
 public:
  CsvFile(const std::string& path, const std::string& header, bool resume, std::int64_t offset);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  std::FILE* get() { return f_; }
  // the offset a checkpoint records: flushed and synced first, so that a checkpoint (itself
  // fsynced) never covers bytes a host crash could still lose
  std::int64_t flush_offset();

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

// ",<v>" with 10 significant digits, or "," alone for NaN (an empty cell: no value)
void write_double(std::FILE* f, double v);

// status.yaml, which `caerl sweep status` and the report read live (written atomically)
struct StatusFile {
  std::string state;
  std::int64_t step = 0, total_steps = 0;
  double steps_per_s = 0.0, last_eval_return = 0.0;
  std::int64_t last_eval_step = 0;
};
void write_status(const std::string& run_dir, const StatusFile& s);

// where one run stands, from <run>/status.yaml (written by the trainer) and its lock
struct RunStatus {
  // pending (nothing yet), running (a process holds the run's lock), done (finished at the
  // configured steps), interrupted (stopped with a checkpoint), failed (the trainer reported an
  // error), stopped (status says running but no process holds the lock: killed), partial
  // (finished at fewer steps than now configured: resumes), unreadable (status.yaml holds a value
  // the trainer never writes: `problem` says where)
  std::string state = "pending";
  std::int64_t step = 0;
  std::int64_t total_steps = 0;
  double steps_per_s = 0.0;
  double last_eval_return = 0.0;
  std::int64_t last_eval_step = -1;  // -1: no evaluation yet
  std::string problem;               // "RUN/status.yaml:LINE: key: expected ..., got '...'" when unreadable
  // the trainer wrote "finished" (done or partial)
  bool finished() const { return state == "done" || state == "partial"; }
};
// lock_is_ours: the caller holds the run directory's lock (train::RunDirLock), so the lock says
// nothing of another process
RunStatus read_status(const std::string& run_dir, std::int64_t configured_total_steps, bool lock_is_ours = false);

// meta.yaml: what the run's networks are, written when a run starts or resumes, so that readers
// (the report's cost table) need not build them: the parameter counts of algos::ParamCount
struct MetaFile {
  std::int64_t params_paper_rule = 0;  // actor + one critic (+ their encoders): the paper's Table 3 rule
  std::int64_t params_total = 0;       // actor + both critics (targets not counted)
};
void write_meta(const std::string& run_dir, const MetaFile& m);
// false when run_dir has no meta.yaml (runs written before it existed); throws on a malformed one,
// naming the file and line
bool read_meta(const std::string& run_dir, MetaFile& m);

// timing.yaml: the wall-clock breakdown of one training session (written atomically)
struct TimingFile {
  std::int64_t steps = 0;
  double wall_s = 0.0, cpu_s = 0.0;
  double env_s = 0.0, act_s = 0.0, sample_s = 0.0, update_s = 0.0, eval_s = 0.0, checkpoint_s = 0.0;
};
void write_timing(const std::string& run_dir, const TimingFile& t);

}  // namespace caerl::train
