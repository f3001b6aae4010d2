// fw_td3: the CAE-TD3 paper's FW-TD3 baseline, TD3 on the last N + 1 observations concatenated;
// the networks and factory are td3's (algos/td3.cpp).
#include "algos/descriptor.h"

namespace caerl::algos {

std::unique_ptr<Algorithm> make_flat_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history);
PythonReference flat_td3_python_reference();

Descriptor fw_td3_descriptor() {
  Descriptor d;
  d.traits.id = "fw_td3";
  d.traits.summary = "TD3 on a fixed window of the last N + 1 observations (the CAE-TD3 paper's FW-TD3)";
  d.traits.default_history = 2;  // a window of 3 observations
  d.traits.independent_critics = true;
  d.traits.td3_core = true;
  d.make = make_flat_td3;
  d.python = flat_td3_python_reference();
  return d;
}

}  // namespace caerl::algos
