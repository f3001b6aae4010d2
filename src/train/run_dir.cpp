#include "train/run_dir.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "config/yaml_reader.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/strings.h"
#include "train/run_lock.h"

namespace caerl::train {

std::string config_conflict(const std::string& run_dir, const config::RunConfig& cfg, const std::string& who) {
  const std::string path = run_dir + "/config.yaml";
  if (!std::filesystem::exists(path)) return "";
  config::RunConfig old;
  try {
    old = config::load_saved_run_config(path, {});
  } catch (const Error& e) {
    return path + ": cannot be read as a run config (" + std::string(e.what()) + ")";
  }
  if (config::config_hash(old) == config::config_hash(cfg)) return "";
  // the first differing setting (the keys config_hash leaves out may differ: a sweep with a larger
  // budget extends its runs)
  const std::string diff = config::first_difference(old, cfg, "run", who);
  if (!diff.empty()) return path + ": trained with a different config than the " + who + "'s (" + diff + ")";
  return path + ": trained with a different config than the " + who + "'s";
}

namespace {
// true when the CSV file at `path` holds a line after its header (a row of results)
bool holds_rows(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  return std::getline(f, line) && std::getline(f, line);
}
}  // namespace

OpenedRunDir open_run_dir(const std::string& run_dir, const config::RunConfig& cfg) {
  namespace fs = std::filesystem;
  CAERL_CHECK(!fs::exists(run_dir) || fs::is_directory(run_dir), run_dir,
              ": exists and is not a directory; --out names the run directory");
  // the run directory's lock first, then the look at what it holds: another process (a second
  // sweep, a duplicate Slurm task) could otherwise finish or start this run in between, and
  // this one would start over on the results it just wrote
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  CAERL_CHECK(!ec, run_dir, ": cannot create the run directory (", ec.message(), ")");
  OpenedRunDir o;
  o.lock = RunDirLock(run_dir);
  // re-running into an existing run directory continues it (sweeps rely on this)
  o.resume = fs::exists(latest_checkpoint_path(run_dir));
  if (o.resume) return o;
  // a run directory without a checkpoint (stopped before its first one) starts over, but only
  // for the same run: never over the results of another config (an unreadable config.yaml
  // counts as another) ...
  const std::string conflict = config_conflict(run_dir, cfg, "command");
  CAERL_CHECK(conflict.empty(), run_dir,
              ": holds a run of a different config and no checkpoint; "
              "refusing to overwrite it: choose another --out (",
              conflict, ")");
  // ... nor over results whose config.yaml is gone ...
  // (a start that failed before its first step, e.g. on a full disk, left at most the
  // header lines: no results, and the same command starts it again)
  const fs::path metrics = fs::path(run_dir) / "metrics.csv";
  CAERL_CHECK(fs::exists(fs::path(run_dir) / "config.yaml") || !holds_rows(metrics.string()), metrics.string(),
              ": results without a config.yaml beside them; refusing to overwrite "
              "them: choose another --out");
  // ... and never over a finished run whose checkpoints were removed, or one whose
  // status.yaml cannot be read
  const RunStatus st = read_status(run_dir, cfg.train.total_steps, true);
  CAERL_CHECK(st.problem.empty(), st.problem,
              "; refusing to train over this run directory: "
              "fix or remove status.yaml, or choose another --out");
  CAERL_CHECK(!st.finished(), run_dir,
              ": holds a finished run (status.yaml) without checkpoints; refusing to train it "
              "again over its results: choose another --out");
  return o;
}

namespace fs = std::filesystem;

std::string metrics_header() {
  using namespace metrics_column;
  return join({kStep, kEvalReturnMean, kEvalReturnStd, kEvalLengthMean, kEpisodes, kEpisodeReturnMean, kCriticLoss,
               kActorLoss, kQMean, kUpdates},
              ",");
}

void write_metrics_row(std::FILE* f, const MetricsRow& r) {
  std::fprintf(f, "%lld", static_cast<long long>(r.step));
  write_double(f, r.eval_return_mean);
  write_double(f, r.eval_return_std);
  write_double(f, r.eval_length_mean);
  std::fprintf(f, ",%lld", static_cast<long long>(r.episodes));
  write_double(f, r.episode_return_mean);
  write_double(f, r.critic_loss);
  write_double(f, r.actor_loss);
  write_double(f, r.q_mean);
  std::fprintf(f, ",%lld\n", static_cast<long long>(r.updates));
}

std::string episodes_header() {
  using namespace episodes_column;
  return join({kStep, kEpisode, kReturn, kLength, kTerminated}, ",");
}

void write_episode_row(std::FILE* f, const EpisodeRow& r) {
  std::fprintf(f, "%lld,%lld,%.10g,%d,%d\n", static_cast<long long>(r.step), static_cast<long long>(r.episode), r.ret,
               r.length, r.terminated ? 1 : 0);
}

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

RunStatus read_status(const std::string& run_dir, std::int64_t configured_total_steps, bool lock_is_ours) {
  RunStatus s;
  s.total_steps = configured_total_steps;
  const std::string path = run_dir + "/status.yaml";
  std::string trainer_state;
  const auto bad = [&](int line, const std::string& key, const std::string& what, const std::string& value) {
    if (s.problem.empty()) {
      s.problem =
          path + ":" + std::to_string(line) + ": " + key + ": expected " + what + ", got '" + printable(value) + "'";
    }
  };
  // no status.yaml: the run has not started. One that is there is the trainer's (written
  // atomically): anything else in it (empty, binary, a bare scalar) makes the run unreadable
  std::optional<std::string> text;
  try {
    text = read_file_if_exists(path, "", 1 << 20);
  } catch (const Error& e) {
    s.problem = e.what();
  }
  if (text) {
    std::istringstream f(*text);
    std::string line;
    int n = 1;
    if (text->find('\0') != std::string::npos) s.problem = path + ": holds NUL bytes: not a status file";
    for (; s.problem.empty() && std::getline(f, line); ++n) {
      const auto colon = line.find(':');
      if (colon == std::string::npos) {
        if (!trim(line).empty() && trim(line)[0] != '#') {
          s.problem = path + ":" + std::to_string(n) + ": expected 'key: value', got '" + printable(line) + "'";
        }
        continue;
      }
      const std::string key = trim(line.substr(0, colon));
      const std::string value = trim(line.substr(colon + 1));
      std::int64_t i = 0;
      double x = 0.0;
      if (key == "state") {
        trainer_state = value;
        if (value != "running" && value != "finished" && value != "interrupted" && value != "failed") {
          bad(n, key, "running, finished, interrupted or failed", value);
        }
      } else if (key == "step" || key == "last_eval_step") {
        if (!parse_int(value, i) || i < (key == "step" ? 0 : -1)) {
          bad(n, key, "a step count", value);
        } else {
          (key == "step" ? s.step : s.last_eval_step) = i;
        }
      } else if (key == "steps_per_s" || key == "last_eval_return") {
        // the trainer writes nan for a return it does not have yet: any number is fine
        if (!parse_double(value, x)) {
          bad(n, key, "a number", value);
        } else {
          (key == "steps_per_s" ? s.steps_per_s : s.last_eval_return) = x;
        }
      }
    }
    if (s.problem.empty() && trainer_state.empty()) {
      s.problem = path + (text->empty() ? ": empty file" : ":1: state: missing") +
                  " (expected state: running, finished, interrupted or failed)";
    }
  }
  if (!lock_is_ours && train::run_dir_locked(run_dir)) {
    s.state = "running";
  } else if (!s.problem.empty()) {
    s.state = "unreadable";
  } else if (trainer_state.empty()) {
    s.state = "pending";
  } else if (trainer_state == "finished") {
    s.state = s.step >= configured_total_steps ? "done" : "partial";
  } else if (trainer_state == "running") {
    s.state = "stopped";  // no process holds the lock: it was killed
  } else {
    s.state = trainer_state;  // interrupted, failed
  }
  return s;
}

void write_meta(const std::string& run_dir, const MetaFile& m) {
  std::ostringstream s;
  s << "# what the run's networks are (caerl train writes it when the run starts or resumes)\n"
    << "params_paper_rule: " << m.params_paper_rule << "\nparams_total: " << m.params_total << "\n";
  write_file_atomically(run_dir + "/meta.yaml", s.str());
}

bool read_meta(const std::string& run_dir, MetaFile& m) {
  const std::string path = run_dir + "/meta.yaml";
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  std::istringstream in(read_file(path, "meta file", 1 << 16));
  std::string line;
  bool rule = false, total = false;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    const std::string l = trim(line);
    if (l.empty() || l[0] == '#') continue;
    const auto colon = l.find(':');
    const std::string key = trim(l.substr(0, colon)),
                      value = colon == std::string::npos ? "" : trim(l.substr(colon + 1));
    const bool digits =
        !value.empty() && value.size() < 19 && value.find_first_not_of("0123456789") == std::string::npos;
    CAERL_CHECK(colon != std::string::npos && (key == "params_paper_rule" || key == "params_total") && digits, path,
                ":", lineno, ": expected 'params_paper_rule: N' or 'params_total: N', got '", printable(l, 80), "'");
    const std::int64_t v = std::stoll(value);
    (key == "params_total" ? total : rule) = true;
    (key == "params_total" ? m.params_total : m.params_paper_rule) = v;
  }
  CAERL_CHECK(rule && total, path, ": expected both params_paper_rule and params_total");
  return true;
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
