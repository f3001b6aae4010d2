// cae_td3_fo: CAE-TD3 with the encoder on the observations only (no action history; the
// CAE-TD3 paper's CAE-TD3-FO row); the networks and factory are cae_td3's (algos/cae_td3.cpp).
#include "algos/descriptor.h"
#include "config/schema.h"

namespace caerl::algos {

Descriptor cae_family_descriptor(std::string id, std::string summary, const std::string& cae_entry);
void check_cae_encoder(const config::RunConfig& c, std::vector<config::ConfigProblem>& out);

Descriptor cae_td3_fo_descriptor() {
  // cae_td3's preset, and what makes it -FO: no action history
  Descriptor d = cae_family_descriptor(
      "cae_td3_fo", "CAE-TD3 encoding the observations only, without the action history (CAE-TD3-FO)",
      ", cae: {action_history: false}");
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
  return d;
}

}  // namespace caerl::algos
