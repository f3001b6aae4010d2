#include "train/run_dir.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace caerl::train {

namespace fs = std::filesystem;

const char* const kMetricsHeader =
    "step,eval/return_mean,eval/return_std,eval/length_mean,train/episodes,"
    "train/episode_return_mean,train/critic_loss,train/actor_loss,train/q_mean,train/updates";
const char* const kEpisodesHeader = "step,episode,return,length,terminated";

std::string default_run_dir(const config::RunConfig& cfg, const std::string& root) {
  return (fs::path(root) / cfg.experiment / (cfg.env.id + "__" + cfg.algo.name + "__s" + std::to_string(cfg.seed)))
      .string();
}

std::string run_config_path(const std::string& run_dir) {
  CAERL_CHECK(fs::exists(run_dir), run_dir, ": does not exist");
  const std::string path = (fs::path(run_dir) / "config.yaml").string();
  CAERL_CHECK(fs::exists(path), run_dir, ": not a run directory (no config.yaml)",
              fs::exists(fs::path(run_dir) / "metrics.csv")
                  ? "; a run whose start never completed (e.g. on a full disk) leaves one like it: start it "
                    "again with the command that started it (caerl train CONFIG.yaml --out " +
                        run_dir + ")"
                  : "");
  return path;
}

std::string latest_checkpoint_path(const std::string& run_dir) {
  return (fs::path(run_dir) / "checkpoints" / "latest.ckpt").string();
}

CsvFile::CsvFile(const std::string& path, const std::string& header, bool resume, std::int64_t offset) : path_(path) {
  if (resume) {
    // the checkpoint says how much of the file it covers: a file missing or shorter than that
    // was truncated or replaced since (resize_file would pad it with NUL bytes, a fresh one
    // would drop every earlier row): refuse rather than lose or invent rows
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    CAERL_CHECK(!ec, path, ": ", ec == std::errc::no_such_file_or_directory ? "missing" : ec.message(),
                ", but the checkpoint covers ", offset,
                " bytes of it; restore the file or start the run afresh (remove the run directory)");
    CAERL_CHECK(size >= static_cast<std::uintmax_t>(offset), path, ": ", size, " bytes, but the checkpoint covers ",
                offset,
                "; the file was truncated or replaced after the checkpoint; restore it or start the run "
                "afresh (remove the run directory)");
    fs::resize_file(path, static_cast<std::uintmax_t>(offset));
    f_ = std::fopen(path.c_str(), "a");
  } else {
    f_ = std::fopen(path.c_str(), "w");
    CAERL_CHECK(f_, path, ": cannot open for writing");
    std::fprintf(f_, "%s\n", header.c_str());
  }
  CAERL_CHECK(f_, path, ": cannot open for writing");
  std::fflush(f_);
}

CsvFile::~CsvFile() {
  if (f_) std::fclose(f_);
}

std::int64_t CsvFile::flush_offset() {
  std::fflush(f_);
  ::fsync(::fileno(f_));
  return static_cast<std::int64_t>(std::ftell(f_));
}

void write_double(std::FILE* f, double v) {
  if (std::isnan(v)) {
    std::fputs(",", f);
  } else {
    std::fprintf(f, ",%.10g", v);
  }
}

void write_status(const std::string& run_dir, const StatusFile& f) {
  std::ostringstream s;
  s << "state: " << f.state << "\nstep: " << f.step << "\ntotal_steps: " << f.total_steps
    << "\nsteps_per_s: " << f.steps_per_s << "\nlast_eval_return: " << f.last_eval_return
    << "\nlast_eval_step: " << f.last_eval_step << "\n";
  write_file_atomically(run_dir + "/status.yaml", s.str());  // the sweep's status table reads it live
}

void write_timing(const std::string& run_dir, const TimingFile& t) {
  std::ostringstream s;
  s << "# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the\n"
    << "# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out\n"
    << "steps: " << t.steps << "\nwall_s: " << t.wall_s
    << "\nsteps_per_s: " << static_cast<double>(t.steps) / std::max(t.wall_s, 1e-9) << "\ncpu_s: " << t.cpu_s
    << "\nenv_s: " << t.env_s << "\nact_s: " << t.act_s << "\nsample_s: " << t.sample_s << "\nupdate_s: " << t.update_s
    << "\neval_s: " << t.eval_s << "\ncheckpoint_s: " << t.checkpoint_s << "\n";
  write_file_atomically(run_dir + "/timing.yaml", s.str());
}

}  // namespace caerl::train
