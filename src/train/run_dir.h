// The run directory: its layout, and the files the trainer writes there (config.yaml,
// metrics.csv, episodes.csv, status.yaml, timing.yaml, log.txt, checkpoints/). Torch-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "config/schema.h"

namespace caerl::train {

// the default run directory: runs/<experiment>/<env>__<algo>__s<seed>
std::string default_run_dir(const config::RunConfig& cfg, const std::string& root = "runs");
// <run_dir>/config.yaml; throws naming run_dir when it does not exist or holds no config.yaml
std::string run_config_path(const std::string& run_dir);
// the checkpoint of a run directory that `--resume` continues from
std::string latest_checkpoint_path(const std::string& run_dir);

// the columns of metrics.csv (one row per evaluation) and episodes.csv (one per training episode)
extern const char* const kMetricsHeader;
extern const char* const kEpisodesHeader;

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

// timing.yaml: the wall-clock breakdown of one training session (written atomically)
struct TimingFile {
  std::int64_t steps = 0;
  double wall_s = 0.0, cpu_s = 0.0;
  double env_s = 0.0, act_s = 0.0, sample_s = 0.0, update_s = 0.0, eval_s = 0.0, checkpoint_s = 0.0;
};
void write_timing(const std::string& run_dir, const TimingFile& t);

}  // namespace caerl::train
