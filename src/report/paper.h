// The CAE-TD3 paper's reference values the report prints beside its own: Table 2 (average return)
// and Table 3 (Hopper-v4 position-only parameters and V100 hours), and the paper's column and row
// orders, read from the one data file src/report/paper_reference.yaml (compiled in). Torch-free.
#pragma once

#include <string>
#include <vector>

namespace caerl::report {

// the paper's Table 2 cell ("-157.70 \pm 11.77" as mean, std) for an algorithm on an env under
// an observation class ("position" or "full"); false when the paper has none
bool paper_table2(const std::string& algo, const std::string& env, const std::string& obs, double& mean, double& std);

// the paper's Table 3 row of an algorithm (Hopper-v4, position only): parameters by the paper's
// rule (0: "NA") and training hours on one V100; false when the paper has none
bool paper_table3(const std::string& algo, long& params, double& hours);

// the paper's column (env) and row (algorithm) orders; others follow in order of appearance
const std::vector<std::string>& paper_env_order();
const std::vector<std::string>& paper_algo_order();

}  // namespace caerl::report
