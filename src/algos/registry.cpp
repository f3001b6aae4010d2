// The registry: the list of algorithm descriptors, one row each (each defined in its own
// algos/<id>.cpp). It also hands the config layer its view of the list (config::algorithm_list).
#include <functional>

#include "algos/descriptor.h"
#include "config/schema.h"
#include "core/error.h"
#include "core/strings.h"

namespace caerl::algos {

Descriptor td3_descriptor();         // algos/td3.cpp
Descriptor fw_td3_descriptor();      // algos/fw_td3.cpp
Descriptor cae_td3_descriptor();     // algos/cae_td3.cpp
Descriptor cae_td3_fo_descriptor();  // algos/cae_td3_fo.cpp
Descriptor lstm_td3_descriptor();    // algos/lstm_td3.cpp
Descriptor rmf_descriptor();         // algos/rmf.cpp

const std::vector<Descriptor>& descriptors() {
  // one row per algorithm, in the order `caerl algos` lists them
  // clang-format off
  static const std::vector<Descriptor> list = {
      td3_descriptor(),
      fw_td3_descriptor(),
      cae_td3_descriptor(),
      cae_td3_fo_descriptor(),
      lstm_td3_descriptor(),
      rmf_descriptor(),
  };
  // clang-format on
  return list;
}

const Descriptor& descriptor(const std::string& id) {
  for (const auto& d : descriptors()) {
    if (d.traits.id == id) return d;
  }
  throw Error("unknown algorithm '" + id + "'; " + did_you_mean(id, config::algo_ids()));
}

void Algorithm::record_attention(std::vector<float>* /*sink*/) {
  throw Error(name() +
              ": its actor has no attention to show; the algorithms whose actor encodes the history with "
              "attention: " +
              config::algo_ids_with(&config::AlgoTraits::cae_encoder) + " (and cae_td3's appendix variants)");
}

int history_length(const config::RunConfig& cfg) {
  const config::AlgoTraits& a = descriptor(cfg.algo.name).traits;
  if (cfg.algo.history < 0) return a.default_history;
  if (a.history_problem) {
    const std::string why = a.history_problem(cfg.algo.history);
    CAERL_CHECK(why.empty(), "algo.history: ", why, ", got ", cfg.algo.history);
  }
  return static_cast<int>(cfg.algo.history);
}

std::unique_ptr<Algorithm> make_algorithm(const config::RunConfig& cfg, const AlgoSpec& spec) {
  const Descriptor& d = descriptor(cfg.algo.name);
  const int history = history_length(cfg);
  // the config layer reports these at the files' lines; a config built in code is checked here
  const auto problems = config::algorithm_problems(cfg);
  CAERL_CHECK(problems.empty(), problems.empty() ? "" : problems.front().key + ": " + problems.front().message);
  return d.make(cfg, spec, history);
}

}  // namespace caerl::algos

namespace caerl::config {

// the config layer's view of the registry (declared in config/algo_traits.h)
const std::vector<AlgoTraits>& algorithm_list() {
  static const std::vector<AlgoTraits> list = [] {
    std::vector<AlgoTraits> traits;
    for (const auto& d : algos::descriptors()) traits.push_back(d.traits);
    return traits;
  }();
  return list;
}

}  // namespace caerl::config
