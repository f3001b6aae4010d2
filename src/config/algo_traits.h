// What the config layer knows of an algorithm: its id, default history and the rule for other
// histories, its preset, its traits, the start-step rule and its own cross-field checks.
// Torch-free. The config layer includes nothing from src/algos: the algorithm registry
// (algos/registry.cpp, a list of descriptors, one per algorithm in algos/<id>.cpp) hands it the
// list by defining algorithm_list() below.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace caerl::config {

struct RunConfig;

// a problem of a whole config that an algorithm's rule finds: reported at `key`'s file:line, or
// at `other`'s when the files do not set `key` (dotted paths, "algo.cae.heads")
struct ConfigProblem {
  std::string key;
  std::string other;
  std::string message;  // "must divide algo.cae.channels (64), got 5"
};

struct AlgoTraits {
  std::string id;
  std::string summary;      // one line for `caerl algos --traits`
  int default_history = 0;  // N when algo.history is -1: windows of N + 1 observations
  // YAML laid under the user's files (built-in defaults < preset < files < --set); "" for none
  std::string preset;
  bool cae_encoder = false;          // its networks are built on the CAE history encoder (algo.cae.*)
  bool independent_critics = false;  // its two critics share nothing: train.critic_threads 2 applies
  bool td3_core = false;             // trained by the one TD3 update (algo.policy_pre_activation_weight applies)
  bool sequences = false;            // trains on subsequences (algo.rmf.seq_len) rather than windows
  // why algo.history = h (>= 0) cannot be used, "" when it can; null: any h
  std::function<std::string(long long h)> history_problem;
  // train.start_steps when the files leave it 0 (null: TD3's rule, config/schema.cpp)
  std::function<long long(const std::string& env_id)> start_steps;
  // the algorithm's own checks of fields that depend on each other (null: none)
  std::function<void(const RunConfig&, std::vector<ConfigProblem>&)> cross_checks;
};

// the algorithms, in the registry's order: defined by the registry (algos/registry.cpp)
const std::vector<AlgoTraits>& algorithm_list();

// the algorithm `id`, or null
const AlgoTraits* find_algorithm(const std::string& id);
// the algorithm `id`; an unknown id throws caerl::Error listing the known ones (did you mean)
const AlgoTraits& algorithm(const std::string& id);
// the ids, in the registry's order
std::vector<std::string> algo_ids();
// the ids that have a trait, for messages: "td3, fw_td3, cae_td3"
std::string algo_ids_with(bool AlgoTraits::*trait);
// the algorithm's problems with `cfg`: its history rule and its own cross-field checks
std::vector<ConfigProblem> algorithm_problems(const RunConfig& cfg);

}  // namespace caerl::config
