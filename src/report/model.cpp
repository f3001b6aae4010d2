#include "report/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/error.h"
#include "core/strings.h"
#include "report/format.h"
#include "report/paper.h"

namespace caerl::report {

namespace {

template <class T>
std::size_t rank(const std::vector<T>& order, const T& x) {
  return static_cast<std::size_t>(std::find(order.begin(), order.end(), x) - order.begin());
}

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

}  // namespace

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

const Cell* Model::cell(const std::string& obs, const std::string& env, const std::string& group) const {
  const auto it = cells.find({obs, env, group});
  return it == cells.end() ? nullptr : &it->second;
}

Model build_model(const std::string& runs_dir, double final_fraction, Score score) {
  Model m;
  m.runs_dir = runs_dir;
  m.final_fraction = final_fraction;
  m.score = score;
  std::vector<std::string> lost;  // run directories whose config.yaml cannot be read
  m.runs = collect_runs(runs_dir, final_fraction, &lost, score);
  const auto& runs = m.runs;
  for (const auto& l : lost)
    std::fprintf(stderr, "caerl report: %s: left out of the report\n", printable(l, 400).c_str());
  CAERL_CHECK(!runs.empty(), runs_dir,
              ": no readable run directories (directories with config.yaml and metrics.csv) below it",
              lost.empty() ? "" : " (" + std::to_string(lost.size()) + " could not be read)");
  m.unreadable = lost;
  for (const auto& r : runs) {
    if (r.state == "unreadable") {
      std::fprintf(stderr, "caerl report: %s: shown as unreadable, not scored\n", printable(r.problem, 400).c_str());
      m.unreadable.push_back(r.dir + ": " + r.problem);
    }
    if (r.state == "incomplete") {
      std::fprintf(stderr,
                   "caerl report: %s; the run says it finished (%lld/%lld steps): shown as incomplete, "
                   "not scored\n",
                   r.problem.c_str(), static_cast<long long>(r.steps_done), static_cast<long long>(r.total_steps));
    }
    m.not_started += r.state == "not started" ? 1u : 0u;
  }

  // tables: one per observation model, columns = envs, rows = groups
  auto& obs_models = m.obs_models;
  auto& envs = m.envs;
  auto& groups = m.groups;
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
  by_order(paper_env_order(), envs);
  by_order(paper_algo_order(), groups);
  std::stable_sort(obs_models.begin(), obs_models.end(), [](const std::string& a, const std::string& b) {
    return (a == "position" ? 0 : a == "full" ? 1 : 2) < (b == "position" ? 0 : b == "full" ? 1 : 2);
  });

  for (const auto& r : runs) {
    Cell& c = m.cells[{r.obs, r.env, r.group}];
    (r.complete() ? c.done : c.partial).push_back(&r);
  }
  for (auto& [k, c] : m.cells) finish_cell(c);

  for (const auto& obs : obs_models) {
    ObsTable t;
    t.obs = obs;
    for (const auto& e : envs) {
      for (const auto& g : groups) {
        if (m.cells.count({obs, e, g})) {
          if (std::find(t.cols.begin(), t.cols.end(), e) == t.cols.end()) t.cols.push_back(e);
          if (std::find(t.rows.begin(), t.rows.end(), g) == t.rows.end()) t.rows.push_back(g);
        }
      }
    }
    std::stable_sort(t.rows.begin(), t.rows.end(), [&](const std::string& a, const std::string& b) {
      return std::find(groups.begin(), groups.end(), a) < std::find(groups.begin(), groups.end(), b);
    });
    // the best mean per column, as printed (two decimals): ties are all bold
    for (const auto& e : t.cols) {
      double top = -INFINITY;
      for (const auto& g : t.rows) {
        const Cell* c = m.cell(obs, e, g);
        if (c != nullptr && !c->done.empty()) top = std::max(top, c->shown_mean);
      }
      t.best[e] = top;
    }
    m.tables.push_back(std::move(t));
  }
  return m;
}

}  // namespace caerl::report
