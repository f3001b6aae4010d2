// cae_td3_fo: CAE-TD3 with the encoder on the observations only (no action history; the
// CAE-TD3 paper's CAE-TD3-FO row); the networks and factory are cae_td3's (algos/cae_td3.cpp).
#include "algos/descriptor.h"
#include "config/schema.h"

namespace caerl::algos {

std::unique_ptr<Algorithm> make_cae_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history);
void check_cae_encoder(const config::RunConfig& c, std::vector<config::ConfigProblem>& out);
PythonReference cae_python_reference();

Descriptor cae_td3_fo_descriptor() {
  constexpr int kHistory = 3;
  Descriptor d;
  d.traits.id = "cae_td3_fo";
  d.traits.summary = "CAE-TD3 encoding the observations only, without the action history (CAE-TD3-FO)";
  d.traits.default_history = kHistory;
  // cae_td3's preset (algos/cae_td3.cpp), and what makes it -FO: no action history
  d.traits.preset = "algo: {history: " + std::to_string(kHistory) +
                    ", policy_pre_activation_weight: 0.001, cae: {action_history: false}}\n"
                    "buffer: {episode_start: random_prefix}\n";
  d.traits.cae_encoder = true;
  d.traits.independent_critics = true;
  d.traits.td3_core = true;
  d.traits.cross_checks = [](const config::RunConfig& c, std::vector<config::ConfigProblem>& out) {
    check_cae_encoder(c, out);
    const auto& cae = c.algo.cae;
    if (cae.variant != 0) {
      out.push_back(
          {"algo.cae.variant", "algo.name",
           "the appendix variants are cae_td3's; cae_td3_fo has variant 0, got " + std::to_string(cae.variant)});
    }
    if (cae.action_history) {
      out.push_back({"algo.cae.action_history", "algo.name",
                     "cae_td3_fo encodes the observations only (cae_td3 is the same with the action history), got "
                     "true"});
    }
  };
  d.make = make_cae_td3;
  d.python = cae_python_reference();
  return d;
}

}  // namespace caerl::algos
