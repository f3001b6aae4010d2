// td3: the reference TD3 (Fujimoto et al. 2018) on the current observation only, on the one TD3
// core. make_flat_td3 also builds fw_td3 (algos/fw_td3.cpp): TD3 on a window of observations.
#include <memory>

#include "algos/descriptor.h"
#include "algos/td3_core.h"
#include "config/schema.h"
#include "nets/flat.h"

namespace caerl::algos {

std::unique_ptr<Algorithm> make_flat_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history) {
  nets::FlatOptions o;
  o.obs_dim = spec.obs_dim;
  o.act_dim = spec.act_dim;
  o.window = history + 1;
  o.hidden = cfg.algo.hidden;
  return make_td3_agent(
      cfg.algo.name, history, spec, [o] { return std::make_shared<nets::FlatActor>(o); },
      [o] { return std::make_shared<nets::FlatTwinCritic>(o); }, td3_options(cfg),
      static_cast<std::uint64_t>(cfg.seed));
}

// sfujim/TD3's train() (scripts/bench/td3_update.py) on (N + 1) * obs_dim inputs: FW-TD3 is TD3
// on the concatenated window
PythonReference flat_td3_python_reference() {
  return {"td3_update.py", "td3", [](const PythonReferenceInput& in, std::string*) {
            return "--obs-dim " + std::to_string((in.history + 1) * in.obs_dim) + " --act-dim " +
                   std::to_string(in.act_dim) + " --batch " + std::to_string(in.batch);
          }};
}

Descriptor td3_descriptor() {
  Descriptor d;
  d.traits.id = "td3";
  d.traits.summary = "TD3 on the current observation (Fujimoto et al. 2018)";
  d.traits.default_history = 0;
  d.traits.independent_critics = true;
  d.traits.td3_core = true;
  d.traits.history_problem = [](long long h) {
    return h > 0 ? "td3 sees the current observation only (history 0); use fw_td3 for a window" : "";
  };
  d.make = make_flat_td3;
  d.python = flat_td3_python_reference();
  return d;
}

}  // namespace caerl::algos
