// Reading run directories for the report: config.yaml, metrics.csv, status.yaml, timing.yaml
// (report.h: collect_runs).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/strings.h"
#include "report/format.h"
#include "report/report.h"
#include "train/run_dir.h"

namespace caerl::report {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_csv(const std::string& line) { return split(line, ','); }

// reads the evaluations of <run>/metrics.csv into r.eval_steps / r.eval_returns. Every row is
// one evaluation (the trainer writes one per evaluation): a row with the header's number of
// cells, a step after the previous row's and within the run's train.total_steps, and a finite
// number in each eval/* column. The first few bad rows go to `problems` as "FILE:LINE: ...";
// returns how many there are. `writing`: the trainer may still be appending, so a last line
// without its newline is a row being written and is skipped.
// scores a finished run by the training episodes that ended at a step >= from (episodes.csv:
// step,episode,return,...); without the file, or without an episode in the window, the run is
// "unscored", saying why
void score_training_episodes(const std::string& dir, double from, RunRecord& r) {
  const std::string path = dir + "/episodes.csv";
  r.final_evals = 0;
  r.final_score = 0.0;
  r.constant_final = false;
  if (!fs::exists(path)) {
    r.state = "unscored";
    r.problem = "no episodes.csv, which --score train reads";
    return;
  }
  std::istringstream f(read_file(path, "", 1ull << 30));
  std::string line;
  std::getline(f, line);
  const auto header = split_csv(trim(line));
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t cs = col(train::episodes_column::kStep), cr = col(train::episodes_column::kReturn);
  if (cs >= header.size() || cr >= header.size()) {
    r.state = "unreadable";
    r.problem = path + ":1: expected the columns step and return in the header";
    return;
  }
  double sum = 0.0;
  int lineno = 1;
  while (std::getline(f, line)) {
    ++lineno;
    const std::string row = trim(line);
    if (row.empty()) continue;
    const auto cells = split_csv(row);
    std::int64_t step = 0;
    double ret = 0.0;
    if (cells.size() != header.size() || !parse_int(trim(cells[cs]), step) || !parse_double(trim(cells[cr]), ret) ||
        !std::isfinite(ret)) {
      r.state = "unreadable";
      r.problem = path + ":" + std::to_string(lineno) + ": expected " + std::to_string(header.size()) +
                  " cells with an integer step and a finite return: " + printable(row);
      r.final_evals = 0;
      r.final_score = 0.0;
      return;
    }
    if (static_cast<double>(step) >= from) {
      sum += ret;
      ++r.final_evals;
    }
  }
  if (r.final_evals == 0) {
    r.state = "unscored";
    r.problem = "no training episode ended at step >= " + num(from, 0);
    return;
  }
  r.final_score = sum / r.final_evals;
}

int read_metrics(const std::string& path, bool writing, RunRecord& r, std::vector<std::string>& problems) {
  std::istringstream f(read_file(path, "", 1ull << 30));
  std::string line;
  if (!std::getline(f, line)) {
    r.problem = path + ": empty file (no header, no evaluations)";
    return 0;
  }
  const auto header = split_csv(trim(line));
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t cs = col(train::metrics_column::kStep), cr = col(train::metrics_column::kEvalReturnMean);
  if (cs >= header.size() || cr >= header.size()) {
    problems.push_back(path + ":1: expected the columns step and eval/return_mean in the header");
    return 1;
  }
  constexpr int kMaxProblems = 5;  // per file
  int bad = 0, lineno = 1, previous_line = 0;
  const auto problem = [&](const std::string& message) {
    if (++bad <= kMaxProblems) problems.push_back(path + ":" + std::to_string(lineno) + ": " + message);
  };
  while (std::getline(f, line)) {
    ++lineno;
    // getline sets eof when the line had no newline: the last line, possibly half-written
    if (writing && f.eof()) break;
    const std::string row = trim(line);
    if (row.empty()) continue;
    const auto cells = split_csv(row);
    if (cells.size() != header.size()) {
      problem("expected " + std::to_string(header.size()) + " comma-separated cells as in the header, got " +
              std::to_string(cells.size()) + ": " + printable(row));
      continue;
    }
    const std::string step_text = trim(cells[cs]);
    std::int64_t step = 0;
    if (!parse_int(step_text, step)) {
      problem("column step: '" + printable(step_text) + "' is not an integer");
      continue;
    }
    // every evaluation column (eval/return_mean, eval/return_std, ...) holds a finite number
    std::string eval_problem;
    for (std::size_t i = 0; i < header.size() && eval_problem.empty(); ++i) {
      if (header[i].rfind(train::metrics_column::kEvalPrefix, 0) != 0) continue;
      const std::string text = trim(cells[i]);
      double v = 0.0;
      if (text.empty()) {
        // the trainer writes a NaN as an empty cell
        eval_problem = "column " + header[i] + ": empty (every row is an evaluation; a NaN is written empty)";
      } else if (!parse_double(text, v)) {
        eval_problem = "column " + header[i] + ": '" + printable(text) + "' is not a number";
      } else if (!std::isfinite(v)) {
        eval_problem = "column " + header[i] + ": '" + printable(text) + "' is not a finite number";
      }
    }
    if (!eval_problem.empty()) {
      problem(eval_problem);
      continue;
    }
    double ret = 0.0;
    parse_double(trim(cells[cr]), ret);
    if (step < 0) {
      problem("column step: expected a step >= 0, got " + step_text);
      continue;
    }
    if (!r.eval_steps.empty() && step <= r.eval_steps.back()) {
      problem("step " + step_text + (step == r.eval_steps.back() ? " repeats" : " comes before") +
              " the step of line " + std::to_string(previous_line) + " (" + std::to_string(r.eval_steps.back()) +
              "): a duplicated or out-of-order row");
      continue;
    }
    if (step > r.total_steps) {
      problem("step " + step_text + " is beyond the run's train.total_steps (" + std::to_string(r.total_steps) +
              " in " + r.config_path + ")");
      continue;
    }
    r.eval_steps.push_back(step);
    r.eval_returns.push_back(ret);
    previous_line = lineno;
  }
  if (bad == 0 && r.eval_steps.empty()) r.problem = path + ": no evaluations (a header only)";
  return bad;
}

// timing.yaml's steps_per_s, steps, wall_s and cpu_s into r (each left 0, unknown, when the file
// lacks it; a value that is not a finite number >= 0 is named on stderr and left unknown too)
void read_timing(const std::string& path, RunRecord& r) {
  std::optional<std::string> file;
  try {
    file = read_file_if_exists(path, "", 1 << 20);
  } catch (const Error& e) {
    std::fprintf(stderr, "caerl report: %s; the run's cost is shown as unknown\n", e.what());
  }
  std::istringstream f(file.value_or(""));
  std::string line;
  int lineno = 0;
  auto value = [&](const char* key, double& out) {
    const std::size_t n = std::strlen(key);
    if (line.rfind(key, 0) != 0 || line.size() <= n || line[n] != ':') return;
    const std::string text = trim(line.substr(n + 1));
    double v = 0.0;
    if (parse_double(text, v) && std::isfinite(v) && v >= 0.0) {
      out = v;
    } else {
      std::fprintf(stderr,
                   "caerl report: %s:%d: %s: expected a finite number >= 0, got '%s'; the run's cost is "
                   "shown as unknown\n",
                   path.c_str(), lineno, key, printable(text).c_str());
    }
  };
  while (std::getline(f, line)) {
    ++lineno;
    value("steps_per_s", r.steps_per_s);
    value("steps", r.timing_steps);
    value("wall_s", r.timing_wall_s);
    value("cpu_s", r.timing_cpu_s);
  }
  // a file with a rate but without wall_s: the session's wall clock from the two
  if (r.timing_wall_s <= 0 && r.timing_steps > 0 && r.steps_per_s > 0) r.timing_wall_s = r.timing_steps / r.steps_per_s;
}

// "Hopper-v4__cae_td3__history-5__s3" -> "cae_td3__history-5"; the algorithm when the name has
// another shape
std::string group_of(const std::string& dir_name, const std::string& env, const std::string& algo, std::int64_t seed) {
  const std::string prefix = env + "__";
  const std::string suffix = "__s" + std::to_string(seed);
  if (dir_name.size() > prefix.size() + suffix.size() && dir_name.rfind(prefix, 0) == 0 &&
      dir_name.compare(dir_name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return dir_name.substr(prefix.size(), dir_name.size() - prefix.size() - suffix.size());
  }
  return algo;
}

// what the seeds of one table cell share: the config without its seed and experiment name
config::RunConfig setting_of(config::RunConfig c) {
  c.seed = 0;
  c.experiment.clear();
  return c;
}

// a run's identity from its config: env, observation, algorithm, seed, steps, line label
RunRecord from_config(const std::string& dir, const std::string& config_path) {
  RunRecord r;
  r.dir = dir;
  r.config_path = config_path;
  const config::RunConfig c = config::load_saved_run_config(config_path);
  r.env = c.env.id;
  r.obs = c.env.obs;
  r.algo = c.algo.name;
  r.seed = c.seed;
  r.total_steps = c.train.total_steps;
  r.run_total_steps = c.train.total_steps;
  r.group = group_of(fs::path(dir).filename().string(), r.env, r.algo, r.seed);
  r.cell_hash = config::config_hash(setting_of(c));
  return r;
}

}  // namespace

const char* score_name(Score s) { return s == Score::kTrain ? "train" : "eval"; }

std::vector<RunRecord> collect_runs(const std::string& runs_dir, double final_fraction, std::vector<std::string>* lost,
                                    Score score) {
  CAERL_CHECK(std::isfinite(final_fraction) && final_fraction > 0.0 && final_fraction <= 1.0,
              "final fraction: expected a number in (0, 1], got ", final_fraction);
  CAERL_CHECK(fs::exists(runs_dir), runs_dir, ": does not exist");
  CAERL_CHECK(fs::is_directory(runs_dir), runs_dir, ": not a directory");
  std::vector<std::string> dirs;
  for (auto it = fs::recursive_directory_iterator(runs_dir); it != fs::recursive_directory_iterator(); ++it) {
    if (!it->is_directory()) continue;
    const fs::path d = it->path();
    if (d.filename() == "checkpoints" || d.filename() == "report") {
      it.disable_recursion_pending();
      continue;
    }
    if (fs::exists(d / "config.yaml") && fs::exists(d / "metrics.csv")) {
      dirs.push_back(d.string());
      it.disable_recursion_pending();
    }
  }
  std::sort(dirs.begin(), dirs.end());
  std::vector<RunRecord> runs;
  std::vector<std::string> problems;  // what makes the set of runs inconsistent (thrown together)
  for (const auto& d : dirs) {
    RunRecord r;
    try {
      r = from_config(d, d + "/config.yaml");
      // in a sweep root the plan is configs/<run>.yaml: a run finished at an older, smaller budget
      // is partial against a larger plan, as `caerl sweep status` says (a run trained beyond a
      // smaller plan is scored on its own budget)
      const fs::path plan = fs::path(d).parent_path() / "configs" / (fs::path(d).filename().string() + ".yaml");
      if (fs::exists(plan)) {
        r.total_steps = std::max(r.total_steps, config::load_saved_run_config(plan.string()).train.total_steps);
      }
    } catch (const Error& e) {
      if (lost != nullptr) lost->push_back(d + ": " + e.what());
      continue;
    }
    const train::RunStatus st = train::read_status(d, r.total_steps);
    r.state = st.state;
    // a run not known to be finished may be mid-row: running (appending), stopped (killed),
    // failed (e.g. a full disk), pending (killed before its first status.yaml), interrupted
    std::vector<std::string> bad_rows;  // the first few
    int bad = 0;
    try {
      bad = read_metrics(d + "/metrics.csv", !st.finished(), r, bad_rows);
    } catch (const Error& e) {
      bad_rows.push_back(e.what());
      bad = 1;
    }
    r.steps_done = std::max(st.step, r.eval_steps.empty() ? 0 : r.eval_steps.back());
    read_timing(d + "/timing.yaml", r);
    // the first step of the window; (1 - 0.7) * 1000 is 300.00000000000006 in doubles, so the
    // comparison allows for rounding (an evaluation at step 300 is in the final 70%)
    const double from = (1.0 - final_fraction) * static_cast<double>(r.total_steps) -
                        1e-9 * static_cast<double>(std::max<std::int64_t>(r.total_steps, 1));
    double s = 0.0, first = 0.0;
    bool same = true;
    for (std::size_t i = 0; i < r.eval_steps.size(); ++i) {
      if (static_cast<double>(r.eval_steps[i]) >= from) {
        if (r.final_evals == 0) first = r.eval_returns[i];
        if (r.eval_returns[i] != first) same = false;
        s += r.eval_returns[i];
        ++r.final_evals;
      }
    }
    if (r.final_evals > 0) r.final_score = s / r.final_evals;
    // evaluations start from the same states every time (re-seeded), so identical returns mean
    // an unchanged deterministic policy, e.g. an actor saturated at the action bounds
    r.constant_final = r.final_evals >= 3 && same;
    // a finished run without evaluations (an empty metrics.csv) or without one in its window
    // cannot be scored: shown with the not-finished runs, saying why
    if (!st.finished()) r.problem.clear();            // not finished: no rows yet is normal
    if (!st.problem.empty()) r.problem = st.problem;  // unreadable status.yaml
    if (r.complete() && r.eval_steps.empty()) {
      r.state = "incomplete";
    } else if (r.complete() && r.final_evals == 0) {
      r.state = "unscored";
      r.problem = "no evaluation at step >= " + num(from, 0) + ", the final " + num(100.0 * final_fraction, 0) + "%";
    }
    // a metrics.csv that cannot be read: the run is shown, not scored, with the first bad row
    if (score == Score::kTrain && r.complete() && bad_rows.empty()) score_training_episodes(d, from, r);
    if (!bad_rows.empty()) {
      r.state = "unreadable";
      r.problem = bad_rows.front() + (bad > 1 ? " (and " + std::to_string(bad - 1) + " more bad rows)" : "");
      r.final_evals = 0;
      r.final_score = 0.0;
    }
    runs.push_back(std::move(r));
  }
  // one run per cell and seed: a second (another sweep root below runs_dir, a copy) would be
  // averaged in twice
  std::map<std::tuple<std::string, std::string, std::string, std::int64_t>, std::string> first_of;
  for (const auto& r : runs) {
    const auto [it, fresh] = first_of.try_emplace({r.obs, r.env, r.group, r.seed}, r.dir);
    if (!fresh) {
      problems.push_back(r.dir + ": a second run of " + r.env + " / " + r.obs + " / " + r.group + " / seed " +
                         std::to_string(r.seed) + " (the first: " + it->second +
                         "); a cell takes one run per seed: point caerl report at one sweep root");
    }
  }
  // ... and the seeds of one setting: runs whose configs differ (a hand-copied run, a sweep
  // re-planned with other settings under the same names) would be averaged as one
  std::map<std::tuple<std::string, std::string, std::string>, const RunRecord*> first_in_cell;
  for (const auto& r : runs) {
    const auto [it, fresh] = first_in_cell.try_emplace({r.obs, r.env, r.group}, &r);
    if (fresh || it->second->cell_hash == r.cell_hash) continue;
    const std::string diff =
        config::first_difference(setting_of(config::load_saved_run_config(it->second->config_path)),
                                 setting_of(config::load_saved_run_config(r.config_path)), "first", "this");
    problems.push_back(r.config_path + ": another config than " + it->second->config_path + " (" + diff +
                       ") in one table cell (" + r.env + " / " + r.obs + " / " + r.group +
                       "): a cell averages the seeds of one setting; give the other setting its own "
                       "group (a sweep axis names it) or report the two apart");
  }
  CAERL_CHECK(problems.empty(), join(problems, "\n"));
  // a sweep root lists every run it was asked for in configs/: those without a run directory
  // yet are shown as not started, never silently missing
  std::vector<std::string> planned;
  for (auto it = fs::recursive_directory_iterator(runs_dir); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path p = it->path();
    if (it->is_directory() && (p.filename() == "checkpoints" || p.filename() == "report")) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file() || p.extension() != ".yaml" || p.parent_path().filename() != "configs") continue;
    const fs::path run = p.parent_path().parent_path() / p.stem();
    if (!fs::exists(run / "metrics.csv")) planned.push_back(p.string());
  }
  std::sort(planned.begin(), planned.end());
  for (const auto& p : planned) {
    RunRecord r = from_config((fs::path(p).parent_path().parent_path() / fs::path(p).stem()).string(), p);
    r.state = "not started";
    runs.push_back(std::move(r));
  }
  return runs;
}

}  // namespace caerl::report
