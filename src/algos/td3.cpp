// td3 (current observation only) and fw_td3 (the last 3 observations concatenated, the CAE-TD3
// paper's FW-TD3 baseline), both on the one TD3 core.
#include <memory>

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

}  // namespace caerl::algos
