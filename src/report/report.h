// `caerl report RUNS_DIR`: run directories -> the paper's tables and figures.
//   results.md, results.tex  per env x algorithm: mean +- std over seeds of each seed's mean
//                            evaluation return over the final 20% of its training steps, the
//                            paper's Table 2 value beside it, the best per column in bold
//   cost.md (in results.md)  parameters (paper rule, total), measured steps/s, projected hours
//                            per 1,000,000 steps, CPU-hours per 1,000,000 steps, the paper's
//                            Table 3 hours (V100)
//   curves_<obs>.csv/.png    learning curves (scripts/report/plot_curves.py draws them)
//   runs.csv                 one row per run found: state, steps, final score
// Partial runs (not finished at their configured steps) are listed with their step count and
// never averaged in. Torch-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "report/paper.h"

namespace caerl::report {

// what scores a run over the final window: its deterministic evaluation returns (metrics.csv,
// the default), or the returns of its training episodes that ended there (episodes.csv). The
// paper's "calculated over the final 200,000 training steps" may mean either.
enum class Score { kEval, kTrain };
// "eval" / "train"
const char* score_name(Score s);

struct ReportOptions {
  std::string runs_dir;
  std::string out_dir;          // "" = <runs_dir>/report
  double final_fraction = 0.2;  // the final share of training steps that scores a run
  Score score = Score::kEval;
  int smooth = 1;  // moving average (evaluations) in the plots
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script;  // scripts/report/plot_curves.py
  bool strict = false;      // a run that cannot be read fails the report (after it is written)
};

struct RunRecord {
  std::string dir;
  std::string config_path;            // <dir>/config.yaml, or the sweep's configs/<run>.yaml
  std::string env, obs, algo, group;  // group: the line label ("cae_td3", "cae_td3__history-5")
  std::int64_t seed = 0;
  // config::config_hash with the seed and the experiment name set to 0 / "": the runs of one
  // cell must agree on it (the budget and checkpoint intervals are not hashed)
  std::uint64_t cell_hash = 0;
  // the budget: config.yaml's, or the sweep's configs/<run>.yaml's when that is larger (a sweep
  // re-planned with more steps: the run is partial until resumed, as `caerl sweep status` says)
  std::int64_t total_steps = 0;
  std::int64_t run_total_steps = 0;  // config.yaml's
  std::int64_t steps_done = 0;
  // as `caerl sweep status` (done, running, partial, ...), and two of its own for runs that say
  // they finished: incomplete (metrics.csv has no evaluations: empty or a header only) and
  // unscored (no evaluation in the final window)
  std::string state;
  std::string problem;  // why a finished run cannot be scored ("" otherwise)
  std::vector<std::int64_t> eval_steps;
  std::vector<double> eval_returns;
  double final_score = 0.0;     // mean eval return (or training-episode return) over the final window
  int final_evals = 0;          // evaluations (or training episodes) in that window
  bool constant_final = false;  // >= 3 of them, all exactly equal: the policy did not change
  // timing.yaml of the last training session (0: unknown)
  double steps_per_s = 0.0;
  double timing_steps = 0.0, timing_wall_s = 0.0;
  double timing_cpu_s = 0.0;  // 0 also for a timing.yaml from before cpu_s existed
  bool complete() const { return state == "done"; }
};

// every run directory (a directory holding config.yaml and metrics.csv) under `runs_dir`,
// sorted by path, then the runs a sweep root lists in configs/ that have no run directory yet
// (state "not started"); `final_fraction` (in (0, 1]) picks the scoring window. Two runs of the
// same observation model, env, group and seed (e.g. two sweep roots below runs_dir) are an error
// naming both, and so are two runs of one cell whose configs differ in more than the seed, the
// experiment name and the budget (they would be averaged as seeds of one setting). Every row of
// metrics.csv must be one evaluation: the header's number of cells, an integer step after the
// previous row's and within train.total_steps, finite numbers in the eval/* columns.
// A run whose metrics.csv or status.yaml cannot be read (a bad row, a half-written last line of a
// finished run, binary bytes) is kept with state "unreadable" and the cause in `problem` (it is
// not scored; its cell marks it as not finished). A run directory whose config.yaml cannot be
// read cannot be placed in a table: it goes to `lost` as "DIR: cause" (when given).
// score kTrain: each finished run is scored by its training episodes that ended in the window
// (episodes.csv: step,episode,return,...; a run without one is "unscored", saying so)
std::vector<RunRecord> collect_runs(const std::string& runs_dir, double final_fraction,
                                    std::vector<std::string>* lost = nullptr, Score score = Score::kEval);

// writes everything; returns the list of files written
std::vector<std::string> write_report(const ReportOptions& o);

}  // namespace caerl::report
