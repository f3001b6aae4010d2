// The report's renderers (internal): the scored model (report/model.h) as Markdown, LaTeX, plain
// text and CSV. Each returns text; report.cpp writes the files.
#pragma once

#include <map>
#include <string>

#include "report/model.h"

namespace caerl::report {

// results.md's head (the protocol) and its tables, one per observation model
std::string results_markdown(const Model& m);
// results.tex: the same tables as one LaTeX table* (booktabs)
std::string results_latex(const Model& m);
// results.txt: one line per cell
std::string results_text(const Model& m);

// one row of the cost table: what the runs of a cell measured, and their networks' sizes
struct CostRow {
  std::string env, obs, group;
  long long params_paper_rule = 0, params_total = 0;
  double steps_per_s = 0.0, steps_per_s_min = 0.0, steps_per_s_max = 0.0;  // 0: unknown
  double cpu_s_per_step = 0.0;                                             // 0: unknown
};
std::string cost_markdown(const std::vector<CostRow>& rows);
std::string cost_csv(const std::vector<CostRow>& rows);

// the runs section of results.md (with the note on constant final evaluations and the runs that
// could not be read), runs.csv, and the learning-curve CSV of each observation model
struct RunsOutput {
  std::string markdown, runs_csv;
  std::vector<std::pair<std::string, std::string>> curves;  // obs -> curves_<obs>.csv, in order of first run
};
RunsOutput render_runs(const Model& m);

}  // namespace caerl::report
