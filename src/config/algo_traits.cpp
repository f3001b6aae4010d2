#include "config/algo_traits.h"

#include "config/schema.h"
#include "core/error.h"
#include "core/strings.h"

namespace caerl::config {

const AlgoTraits* find_algorithm(const std::string& id) {
  for (const auto& a : algorithm_list()) {
    if (a.id == id) return &a;
  }
  return nullptr;
}

const AlgoTraits& algorithm(const std::string& id) {
  if (const AlgoTraits* a = find_algorithm(id)) return *a;
  throw Error("unknown algorithm '" + id + "'; " + did_you_mean(id, algo_ids()));
}

std::vector<std::string> algo_ids() {
  std::vector<std::string> ids;
  for (const auto& a : algorithm_list()) ids.push_back(a.id);
  return ids;
}

std::string algo_ids_with(bool AlgoTraits::*trait) {
  std::vector<std::string> ids;
  for (const auto& a : algorithm_list()) {
    if (a.*trait) ids.push_back(a.id);
  }
  return join(ids);
}

std::vector<ConfigProblem> algorithm_problems(const RunConfig& cfg) {
  std::vector<ConfigProblem> problems;
  const AlgoTraits* a = find_algorithm(cfg.algo.name);
  if (a == nullptr) return problems;  // the name itself is reported where it is read
  if (a->cross_checks) a->cross_checks(cfg, problems);
  // what the algorithm's history can be (-1: its default)
  if (cfg.algo.history >= 0 && a->history_problem) {
    if (const std::string why = a->history_problem(cfg.algo.history); !why.empty()) {
      problems.push_back({"algo.history", "algo.name", why + ", got " + std::to_string(cfg.algo.history)});
    }
  }
  return problems;
}

}  // namespace caerl::config
