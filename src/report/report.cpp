// The report: collect run directories, score them the paper's way, write tables, CSV for the
// plotter, and call it.
#include "report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/strings.h"
#include "envs/observation.h"
#include "envs/registry.h"
#include "sweep/runner.h"

namespace caerl::report {

namespace fs = std::filesystem;

namespace {

// ---- the paper's numbers ----------------------------------------------------------------------

struct PaperCell {
  const char* algo;
  const char* env;
  const char* obs;  // position | full
  double mean, std;
};
// Table 2 of the CAE-TD3 paper. Its "Pendulum-v4" is Pendulum-v1 (docs/experiments.md).
constexpr PaperCell kTable2[] = {
    {"cae_td3", "Ant-v4", "position", 2520.99, 317.59},   {"cae_td3", "Pendulum-v1", "position", -157.70, 11.77},
    {"cae_td3", "Hopper-v4", "position", 981.17, 66.70},  {"cae_td3", "Walker2d-v4", "position", 1907.39, 168.27},
    {"rmf", "Ant-v4", "position", 1676.61, 171.34},       {"rmf", "Pendulum-v1", "position", -178.69, 22.1},
    {"rmf", "Hopper-v4", "position", 802.22, 48.14},      {"rmf", "Walker2d-v4", "position", 1970.68, 179.72},
    {"fw_td3", "Ant-v4", "position", 725.27, 165.50},     {"fw_td3", "Pendulum-v1", "position", -160.70, 10.44},
    {"fw_td3", "Hopper-v4", "position", 591.22, 16.10},   {"fw_td3", "Walker2d-v4", "position", 303.45, 23.34},
    {"lstm_td3", "Ant-v4", "position", 1203.98, 98.37},   {"lstm_td3", "Pendulum-v1", "position", -391.33, 31.56},
    {"lstm_td3", "Hopper-v4", "position", 536.28, 17.10}, {"lstm_td3", "Walker2d-v4", "position", 679.70, 35.53},
    {"cae_td3_fo", "Ant-v4", "full", 4586.06, 97.39},     {"cae_td3_fo", "Pendulum-v1", "full", -187.78, 94.27},
    {"cae_td3_fo", "Hopper-v4", "full", 2302.01, 104.85}, {"cae_td3_fo", "Walker2d-v4", "full", 3903.26, 210.47},
    {"td3", "Ant-v4", "full", 3239.46, 219.17},           {"td3", "Pendulum-v1", "full", -154.79, 7.34},
    {"td3", "Hopper-v4", "full", 3073.67, 111.13},        {"td3", "Walker2d-v4", "full", 3326.81, 265.54},
    {"lstm_td3", "Ant-v4", "full", 3856.28, 106.30},      {"lstm_td3", "Pendulum-v1", "full", -146.91, 7.82},
    {"lstm_td3", "Hopper-v4", "full", 3136.92, 112.05},   {"lstm_td3", "Walker2d-v4", "full", 3383.26, 125.47},
};

// Table 3 (Hopper-v4, position only): parameters (paper rule) and training hours on a V100
struct PaperCost {
  const char* algo;
  long params;  // 0: "NA"
  double hours;
};
constexpr PaperCost kTable3[] = {
    {"cae_td3", 200231, 6.48}, {"rmf", 199104, 7.78}, {"lstm_td3", 150658, 4.92}, {"fw_td3", 0, 1.83}};

// the paper's column and row orders; others follow in order of appearance
const std::vector<std::string> kEnvOrder = {"Ant-v4", "Pendulum-v1", "Hopper-v4", "Walker2d-v4", "InvertedPendulum-v4"};
const std::vector<std::string> kAlgoOrder = {"cae_td3", "cae_td3_fo", "rmf", "fw_td3", "td3", "lstm_td3"};

// ---- reading run directories -----------------------------------------------------------------

std::vector<std::string> split_csv(const std::string& line) { return split(line, ','); }

// reads the evaluations of <run>/metrics.csv into r.eval_steps / r.eval_returns. Every row is
// one evaluation (the trainer writes one per evaluation): a row with the header's number of
// cells, a step after the previous row's and within the run's train.total_steps, and a finite
// number in each eval/* column. The first few bad rows go to `problems` as "FILE:LINE: ...";
// returns how many there are. `writing`: the trainer may still be appending, so a last line
// without its newline is a row being written and is skipped.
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
  const std::size_t cs = col("step"), cr = col("eval/return_mean");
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
      if (header[i].rfind("eval/", 0) != 0) continue;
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

template <class T>
std::size_t rank(const std::vector<T>& order, const T& x) {
  return static_cast<std::size_t>(std::find(order.begin(), order.end(), x) - order.begin());
}

// ---- formatting --------------------------------------------------------------------------------

// a CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break
std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string num(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// 600, 36,025 -> "36.0k" is too coarse for a step count, so: exact below 10,000 ("4,321"),
// then k with one decimal only where it is exact ("36k", "36.5k", else "36,025"), M likewise
std::string steps_short(std::int64_t s) {
  if (s >= 1000000 && s % 100000 == 0) return num(static_cast<double>(s) / 1e6, s % 1000000 ? 1 : 0) + "M";
  if (s >= 1000 && s % 100 == 0) return num(static_cast<double>(s) / 1e3, s % 1000 ? 1 : 0) + "k";
  return with_commas(s);
}

// LaTeX text-mode escape of a name (algorithm groups, env ids, observation models)
std::string tex_text(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '_':
      case '&':
      case '%':
      case '#':
      case '$':
      case '{':
      case '}':
        out += '\\';
        out += ch;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

struct Cell {
  std::vector<const RunRecord*> done, partial;
  double mean = 0.0, std = 0.0;
  double shown_mean = 0.0;  // the mean as printed (two decimals), which the bold rule compares
};

void finish_cell(Cell& c) {
  if (c.done.empty()) return;
  double s = 0.0;
  for (const auto* r : c.done) s += r->final_score;
  c.mean = s / static_cast<double>(c.done.size());
  double v = 0.0;
  for (const auto* r : c.done) v += (r->final_score - c.mean) * (r->final_score - c.mean);
  c.std = std::sqrt(v / static_cast<double>(c.done.size()));
  c.shown_mean = std::stod(num(c.mean));
}

// "20k, 100k" when the cell's runs have different budgets ("" when they agree)
std::string budget_note(const Cell& c) {
  std::set<std::int64_t> budgets;
  for (const auto* r : c.done) budgets.insert(r->total_steps);
  for (const auto* r : c.partial) budgets.insert(r->total_steps);
  if (budgets.size() < 2) return "";
  std::vector<std::string> parts;
  for (auto b : budgets) parts.push_back(steps_short(b));
  return join(parts, ", ");
}

std::string partial_note(const Cell& c) {
  if (c.partial.empty()) return "";
  std::vector<std::string> parts;
  for (const auto* r : c.partial) {
    parts.push_back("s" + std::to_string(r->seed) + " " + r->state + " at " + steps_short(r->steps_done) + "/" +
                    steps_short(r->total_steps) + (r->problem.empty() ? "" : " (" + r->problem + ")"));
  }
  return join(parts, ", ");
}

}  // namespace

bool paper_table2(const std::string& algo, const std::string& env, const std::string& obs, double& mean, double& std) {
  for (const auto& c : kTable2) {
    if (algo == c.algo && env == c.env && obs == c.obs) {
      mean = c.mean;
      std = c.std;
      return true;
    }
  }
  return false;
}

std::vector<RunRecord> collect_runs(const std::string& runs_dir, double final_fraction,
                                    std::vector<std::string>* lost) {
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
    const sweep::RunStatus st = sweep::read_status(d, r.total_steps);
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

std::vector<std::string> write_report(const ReportOptions& o) {
  std::vector<std::string> lost;  // run directories whose config.yaml cannot be read
  const std::vector<RunRecord> runs = collect_runs(o.runs_dir, o.final_fraction, &lost);
  for (const auto& l : lost)
    std::fprintf(stderr, "caerl report: %s: left out of the report\n", printable(l, 400).c_str());
  CAERL_CHECK(!runs.empty(), o.runs_dir,
              ": no readable run directories (directories with config.yaml and metrics.csv) below it",
              lost.empty() ? "" : " (" + std::to_string(lost.size()) + " could not be read)");
  std::vector<std::string> unreadable = lost;
  for (const auto& r : runs) {
    if (r.state == "unreadable") {
      std::fprintf(stderr, "caerl report: %s: shown as unreadable, not scored\n", printable(r.problem, 400).c_str());
      unreadable.push_back(r.dir + ": " + r.problem);
    }
    if (r.state == "incomplete") {
      std::fprintf(stderr,
                   "caerl report: %s; the run says it finished (%lld/%lld steps): shown as incomplete, "
                   "not scored\n",
                   r.problem.c_str(), static_cast<long long>(r.steps_done), static_cast<long long>(r.total_steps));
    }
  }
  const fs::path out = o.out_dir.empty() ? fs::path(o.runs_dir) / "report" : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  CAERL_CHECK(!ec, out.string(), ": cannot create the report directory (", ec.message(), ")");
  std::vector<std::string> written;

  // tables: one per observation model, columns = envs, rows = groups
  std::vector<std::string> obs_models, envs, groups;
  for (const auto& r : runs) {
    if (std::find(obs_models.begin(), obs_models.end(), r.obs) == obs_models.end()) obs_models.push_back(r.obs);
    if (std::find(envs.begin(), envs.end(), r.env) == envs.end()) envs.push_back(r.env);
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  }
  const auto by_order = [](const std::vector<std::string>& order, std::vector<std::string>& v) {
    std::stable_sort(v.begin(), v.end(), [&](const std::string& a, const std::string& b) {
      // a group sorts by its algorithm ("cae_td3__history-5" after "cae_td3")
      const auto ra = rank(order, a.substr(0, a.find("__"))), rb = rank(order, b.substr(0, b.find("__")));
      return ra < rb;
    });
  };
  by_order(kEnvOrder, envs);
  by_order(kAlgoOrder, groups);
  std::stable_sort(obs_models.begin(), obs_models.end(), [](const std::string& a, const std::string& b) {
    return (a == "position" ? 0 : a == "full" ? 1 : 2) < (b == "position" ? 0 : b == "full" ? 1 : 2);
  });

  std::map<std::tuple<std::string, std::string, std::string>, Cell> cells;  // obs, env, group
  for (const auto& r : runs) {
    Cell& c = cells[{r.obs, r.env, r.group}];
    (r.complete() ? c.done : c.partial).push_back(&r);
  }
  for (auto& [k, c] : cells) finish_cell(c);

  const std::string pct = num(100.0 * o.final_fraction, 0);
  std::ostringstream md, tex, txt;  // txt: results.txt, the plain summary `caerl report` prints
  std::size_t not_started = 0;
  for (const auto& r : runs) not_started += r.state == "not started" ? 1u : 0u;
  md << "# Results\n\nGenerated by `caerl report " << o.runs_dir << "` from " << runs.size() - not_started
     << " run directories" << (not_started ? " (and " + std::to_string(not_started) + " planned runs not started)" : "")
     << ".\n\n"
     << "**Protocol.** For each run (one seed), the score is the mean of its deterministic evaluation returns "
     << "(each the mean over the run's `eval.episodes` episodes) at the evaluations in the final " << pct
     << "% of its configured training steps (step >= " << num(1.0 - o.final_fraction, 2)
     << " x `train.total_steps`). A cell is the mean +- standard deviation (population, over seeds) of those "
     << "scores, over the runs that finished; `n` is the number of seeds. Runs that have not finished are "
     << "listed in the cell with their step count and are not averaged in. The paper's Table 2 value is "
     << "given beside each cell it has, for reference, whatever the budget of our runs; the paper states it as "
     << "\"the mean +- one standard deviation, calculated over the final 200,000 training steps for each random "
     << "seed\" of 1M-step runs (100k for its Pendulum, window not restated; the number of seeds is not given, "
     << "and its std may be over evaluations rather than over seeds). Its \"Pendulum-v4\" is shown under "
     << "Pendulum-v1 (docs/experiments.md). **Bold**: the best mean in the column (ties all bold).\n\n";
  tex << "% generated by caerl report " << o.runs_dir
      << "\n% protocol: mean +- population std over seeds of each seed's mean "
      << "evaluation return over the final " << pct << "% of training steps; n = seeds; paper values in parentheses\n"
      << "% needs \\usepackage{booktabs}\n"
      << "\\begin{table*}[t]\n\\centering\n\\begin{tabular}{l" << std::string(envs.size(), 'c') << "}\n\\toprule\n";
  for (const auto& e : envs) tex << " & " << tex_text(e);
  bool any_budget_note = false;
  std::vector<std::string> unfinished_tex;  // "cell: what did not finish", for the caption
  tex << " \\\\\n";

  for (const auto& obs : obs_models) {
    std::vector<std::string> cols, rows;
    for (const auto& e : envs) {
      for (const auto& g : groups) {
        if (cells.count({obs, e, g})) {
          if (std::find(cols.begin(), cols.end(), e) == cols.end()) cols.push_back(e);
          if (std::find(rows.begin(), rows.end(), g) == rows.end()) rows.push_back(g);
        }
      }
    }
    std::stable_sort(rows.begin(), rows.end(), [&](const std::string& a, const std::string& b) {
      return std::find(groups.begin(), groups.end(), a) < std::find(groups.begin(), groups.end(), b);
    });
    // the best mean per column, as printed (two decimals): ties are all bold
    std::map<std::string, double> best;
    for (const auto& e : cols) {
      double top = -INFINITY;
      for (const auto& g : rows) {
        auto it = cells.find({obs, e, g});
        if (it != cells.end() && !it->second.done.empty()) top = std::max(top, it->second.shown_mean);
      }
      best[e] = top;
    }
    md << "## Observation: `" << obs << "`\n\n| algorithm |";
    for (const auto& e : cols) md << " " << e << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < cols.size(); ++i) md << "---|";
    md << "\n";
    tex << "\\midrule\n\\multicolumn{" << envs.size() + 1 << "}{c}{Observation: " << tex_text(obs)
        << "} \\\\\n\\midrule\n";
    for (const auto& g : rows) {
      md << "| " << g << " |";
      tex << tex_text(g);
      for (const auto& e : envs) {
        auto it = cells.find({obs, e, g});
        const bool shown = std::find(cols.begin(), cols.end(), e) != cols.end();
        std::string m, t;
        if (it != cells.end()) {
          const Cell& c = it->second;
          std::string line = obs + "  " + e + "  " + g + ": ";
          if (!c.done.empty()) {
            const std::string v = num(c.mean) + " ± " + num(c.std);
            line += v + " (" + std::to_string(c.done.size()) + (c.done.size() == 1 ? " seed)" : " seeds)");
            const bool b = c.shown_mean == best[e];
            m = (b ? "**" + v + "**" : v) + " (n=" + std::to_string(c.done.size()) + ")";
            // \\boldmath bolds the minus and \\pm too (\\mathbf bolds the digits only)
            const std::string tv = "$" + num(c.mean) + " \\pm " + num(c.std) + "$";
            t = (b ? "{\\boldmath" + tv + "}" : tv) + " {\\scriptsize $n{=}" + std::to_string(c.done.size()) + "$}";
          } else {
            m = "—";
            t = "--";
            line += "no finished run";
          }
          const std::string algo = g.find("__") == std::string::npos ? g : "";
          double pm = 0, ps = 0;
          if (!algo.empty() && paper_table2(algo, e, obs, pm, ps)) {
            m += "<br>paper: " + num(pm) + " ± " + num(ps);
            line += "   paper " + num(pm) + " ± " + num(ps);
            t += " ($" + num(pm) + " \\pm " + num(ps) + "$)";
          }
          if (const std::string b = budget_note(c); !b.empty()) {
            any_budget_note = true;
            m += "<br>budgets differ: " + b + " (each seed scored on its own final " + pct + "%)";
            line += "   budgets differ: " + b;
            t += "$^\\S$";
          }
          if (!c.partial.empty()) {
            m += "<br>not finished: " + partial_note(c);
            line += "   not finished: " + partial_note(c);
            t += "$^\\dagger$";
            unfinished_tex.push_back(
                tex_text(g + ", " + e + (obs_models.size() > 1 ? " (" + obs + ")" : "") + ": " + partial_note(c)));
          }
          txt << line << "\n";
        } else if (shown) {
          m = "no runs";
          t = "--";
        } else {
          t = "";
        }
        if (shown) md << " " << m << " |";
        tex << " & " << t;
      }
      md << "\n";
      tex << " \\\\\n";
    }
    md << "\n";
  }
  tex << "\\bottomrule\n\\end{tabular}\n\\caption{Average return (mean $\\pm$ std over seeds of the mean evaluation "
      << "return over the final " << pct << "\\% of training steps; population std; $n$ seeds); the paper's values "
      << "in parentheses; $^\\dagger$: some runs of the cell had not finished and are not included"
      << (unfinished_tex.empty() ? "" : " (" + join(unfinished_tex, "; ") + ")")
      << (any_budget_note ? "; $^\\S$: the cell's runs have different training budgets" : "") << ".}\n\\end{table*}\n";

  // cost: per algorithm group x env x obs
  md << "## Cost\n\nParameters: the paper's Table 3 rule (actor + one critic with their encoders and "
     << "normalisation layers) and the total (actor + both critics, targets not counted), from the run's "
     << "config. Steps/s: the finished runs' last training sessions (`timing.yaml`: wall clock, everything "
     << "included: environment, updates, evaluation, checkpoints) pooled, their steps over their seconds, "
     << "with the range of the runs' own rates when they differ; measured as the runs ran, so a run that "
     << "shared a core with others, or ran while the machine did other work, counts slower. Hours per 1M "
     << "steps = 1,000,000 / steps/s / 3600. CPU-hours per 1M steps (the sessions' CPU time over their "
     << "steps, `cpu_s` in `timing.yaml`, all threads, pooled likewise) leave waiting for a core out. The "
     << "paper's hours are "
     << "its Table 3 (Hopper-v4 position-only, 1M steps, one V100 GPU).\n\n"
     << "| env | obs | algorithm | params (paper rule) | params (total) | steps/s | hours per 1M steps | CPU-hours per "
        "1M steps | paper hours (V100) | paper params |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::ofstream cost_csv(out / "cost.csv");
  cost_csv << "env,obs,group,params_paper_rule,params_total,steps_per_s,steps_per_s_min,steps_per_s_max,hours_per_1m,"
              "cpu_hours_per_1m,paper_hours,paper_params\n";
  for (const auto& obs : obs_models) {
    for (const auto& e : envs) {
      for (const auto& g : groups) {
        auto it = cells.find({obs, e, g});
        if (it == cells.end()) continue;
        const Cell& c = it->second;
        const RunRecord& first = c.done.empty() ? *c.partial.front() : *c.done.front();
        const config::RunConfig cfg = config::load_saved_run_config(first.config_path);
        const auto& spec = envs::env_spec(cfg.env.id);
        const auto model = envs::ObsModel::parse(cfg.env.obs, spec);
        const auto algo = algos::make_algorithm(cfg, {model.dim(), spec.act_dim});
        const auto p = algo->params();
        // pooled over the finished runs that have the figures: total steps over total seconds (a
        // mean of rates would weigh a short session like a long one); 0 when none has them
        double steps = 0.0, wall = 0.0, cpu_steps = 0.0, cpu_s = 0.0;
        double lo = INFINITY, hi = 0.0;
        for (const auto* r : c.done) {
          if (r->timing_steps > 0 && r->timing_wall_s > 0) {
            steps += r->timing_steps;
            wall += r->timing_wall_s;
            lo = std::min(lo, r->timing_steps / r->timing_wall_s);
            hi = std::max(hi, r->timing_steps / r->timing_wall_s);
          }
          if (r->timing_steps > 0 && r->timing_cpu_s > 0) {
            cpu_steps += r->timing_steps;
            cpu_s += r->timing_cpu_s;
          }
        }
        const double sps = wall > 0 ? steps / wall : 0.0;
        const double cpu = cpu_steps > 0 ? cpu_s / cpu_steps : 0.0;
        const std::string cpu_hours = cpu > 0 ? num(cpu * 1e6 / 3600.0) : "-";
        std::string sps_md = sps > 0 ? num(sps, 1) : "-";
        if (sps > 0 && num(lo, 1) != num(hi, 1)) sps_md += " (" + num(lo, 1) + "–" + num(hi, 1) + ")";
        std::string paper_h = "-", paper_p = "-";
        if (e == "Hopper-v4" && obs == "position") {
          for (const auto& pc : kTable3) {
            if (g == pc.algo) {
              paper_h = num(pc.hours);
              paper_p = pc.params > 0 ? std::to_string(pc.params) : "NA";
            }
          }
        }
        const std::string hours = sps > 0 ? num(1e6 / sps / 3600.0) : "-";
        md << "| " << e << " | " << obs << " | " << g << " | " << p.paper_rule << " | " << p.total << " | " << sps_md
           << " | " << hours << " | " << cpu_hours << " | " << paper_h << " | " << paper_p << " |\n";
        // unknown figures are empty cells (not 0, not "-")
        const auto csv = [](const std::string& v) { return v == "-" ? std::string() : v; };
        cost_csv << e << "," << obs << "," << g << "," << p.paper_rule << "," << p.total << ","
                 << (sps > 0 ? num(sps, 3) : "") << "," << (sps > 0 ? num(lo, 3) : "") << ","
                 << (sps > 0 ? num(hi, 3) : "") << "," << csv(hours) << "," << csv(cpu_hours) << "," << csv(paper_h)
                 << "," << csv(paper_p) << "\n";
      }
    }
  }
  written.push_back((out / "cost.csv").string());

  // every run, and the learning curves
  md << "\n## Runs\n\n| run | state | steps | final-" << pct << "% score (evaluations) |\n|---|---|---|---|\n";
  std::ofstream runs_csv(out / "runs.csv");
  runs_csv << "dir,env,obs,group,algo,seed,state,steps_done,total_steps,final_score,final_evals,steps_per_s,"
              "constant_final\n";
  bool any_constant = false;
  std::map<std::string, std::ofstream> curves;
  for (const auto& r : runs) {
    const std::string rel = fs::relative(r.dir, o.runs_dir).string();
    md << "| " << rel << " | " << r.state << " | " << r.steps_done << "/" << r.total_steps << " | "
       << (r.complete() ? num(r.final_score) + " (" + std::to_string(r.final_evals) + ")" : "-")
       << (r.constant_final ? " ‡" : "") << " |\n";
    any_constant = any_constant || r.constant_final;
    runs_csv << csv_field(rel) << "," << r.env << "," << csv_field(r.obs) << "," << csv_field(r.group) << "," << r.algo
             << "," << r.seed << "," << r.state << "," << r.steps_done << "," << r.total_steps << ","
             << (r.complete() ? num(r.final_score, 4) : "") << "," << r.final_evals << ","
             << (r.steps_per_s > 0 ? num(r.steps_per_s, 3) : "") << "," << (r.constant_final ? 1 : 0) << "\n";
    auto [it, fresh] = curves.try_emplace(r.obs);
    if (fresh) {
      const fs::path p = out / ("curves_" + r.obs + ".csv");
      it->second.open(p);
      it->second << "panel,line,seed,step,return,complete\n";
      written.push_back(p.string());
    }
    const std::string label = r.group.find("__") == std::string::npos ? r.group : [&] {
      std::string l = r.group;
      for (std::size_t at; (at = l.find("__")) != std::string::npos;) l.replace(at, 2, " ");
      return l;
    }();
    for (std::size_t i = 0; i < r.eval_steps.size(); ++i) {
      it->second << r.env << "," << csv_field(label) << "," << r.seed << "," << r.eval_steps[i] << ","
                 << num(r.eval_returns[i], 4) << "," << (r.complete() ? 1 : 0) << "\n";
    }
  }
  for (auto& [obs, f] : curves) f.close();
  written.push_back((out / "runs.csv").string());
  if (any_constant) {
    md << "\n‡ Every evaluation in the final window returned exactly the same value. Evaluations start "
       << "from the same states each time, so the deterministic policy did not change there (for example "
       << "an actor saturated at the action bounds, whose tanh passes no gradient; `caerl eval RUN_DIR "
       << "--trajectory FILE.csv` shows its actions). Such runs are scored like any other.\n";
  }

  if (!unreadable.empty()) {
    md << "\n## Runs that could not be read\n\nNot scored; a cell that lost one is marked as not finished.\n\n";
    for (const auto& u : unreadable) md << "- " << printable(u, 400) << "\n";
  }

  // the figures
  md << "\n## Learning curves\n\n";
  for (const auto& obs : obs_models) {
    const std::string csv = (out / ("curves_" + obs + ".csv")).string();
    const std::string png = (out / ("curves_" + obs + ".png")).string();
    const std::string cmd = shell_quote(o.python) + " " + shell_quote(o.plot_script) + " " + shell_quote(csv) +
                            " --out " + shell_quote(png) + " --smooth " + std::to_string(o.smooth) + " --title " +
                            shell_quote("Observation: " + obs) + " --ylabel 'average return (evaluation)'";
    bool drawn = false;
    if (o.plots) {
      if (!fs::exists(o.python) || !fs::exists(o.plot_script)) {
        std::fprintf(stderr,
                     "caerl report: cannot draw %s: %s or %s is missing (./scripts/setup.sh installs "
                     "python3-matplotlib); draw it later with: %s\n",
                     png.c_str(), o.python.c_str(), o.plot_script.c_str(), cmd.c_str());
      } else {
        const int rc = std::system((cmd + " >/dev/null").c_str());
        drawn = rc == 0;
        if (!drawn) std::fprintf(stderr, "caerl report: the plotter failed (%d): %s\n", rc, cmd.c_str());
      }
    }
    if (drawn) {
      written.push_back(png);
      md << "![" << obs << "](" << fs::path(png).filename().string() << ")\n\n";
    } else {
      md << "(not drawn; `" << cmd << "`)\n\n";
    }
  }

  std::ofstream(out / "results.md") << md.str();
  std::ofstream(out / "results.tex") << tex.str();
  std::ofstream(out / "results.txt") << "# mean ± std over seeds of each seed's mean evaluation return over the final "
                                     << pct << "% of its training steps (finished runs only)\n"
                                     << txt.str();
  written.insert(written.begin(),
                 {(out / "results.md").string(), (out / "results.tex").string(), (out / "results.txt").string()});
  CAERL_CHECK(!o.strict || unreadable.empty(), unreadable.size(), " run(s) could not be read (listed above and in ",
              (out / "results.md").string(), "); --strict makes that an error");
  return written;
}

}  // namespace caerl::report
