// The report's model (internal): the runs found, grouped into cells (observation model x env x
// algorithm group) and scored, in the paper's orders. The renderers (report/render.h) turn it into
// tables; nothing here formats a table.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "report/report.h"

namespace caerl::report {

struct Cell {
  std::vector<const RunRecord*> done, partial;
  double mean = 0.0, std = 0.0;
  double shown_mean = 0.0;  // the mean as printed (two decimals), which the bold rule compares
};

// one table: an observation model, the envs (columns) and groups (rows) it has cells for, and the
// best shown mean per column (ties are all bold)
struct ObsTable {
  std::string obs;
  std::vector<std::string> cols, rows;
  std::map<std::string, double> best;
};

struct Model {
  std::string runs_dir;
  double final_fraction = 0.2;
  Score score = Score::kEval;
  std::vector<RunRecord> runs;
  std::vector<std::string> unreadable;  // "DIR: cause" of every run that could not be read
  std::size_t not_started = 0;
  std::vector<std::string> obs_models, envs, groups;                        // in the paper's orders
  std::map<std::tuple<std::string, std::string, std::string>, Cell> cells;  // obs, env, group
  std::vector<ObsTable> tables;                                             // one per obs model
  const Cell* cell(const std::string& obs, const std::string& env, const std::string& group) const;
};

// collects and scores the runs below runs_dir (collect_runs), saying on stderr which could not be
// read or scored; an error when none can be read
Model build_model(const std::string& runs_dir, double final_fraction, Score score = Score::kEval);

// "20k, 100k" when the cell's runs have different budgets ("" when they agree)
std::string budget_note(const Cell& c);
// the cell's unfinished runs: "s1 running at 36k/100k, ..." ("" when none)
std::string partial_note(const Cell& c);

}  // namespace caerl::report
