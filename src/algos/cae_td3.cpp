// cae_td3 and cae_td3_fo (and the appendix variants, algo.cae.variant) on the one TD3 core:
// the CAE-TD3 paper's eqs. (1)-(4) and Algorithm 1 (the random prefix is the trainer's
// buffer.episode_start: random_prefix, set by the algorithm's preset).
#include <memory>

#include "algos/td3_core.h"
#include "config/schema.h"
#include "core/error.h"
#include "nets/cae.h"

namespace caerl::algos {

nets::CaeNetOptions cae_net_options(const config::RunConfig& cfg, const AlgoSpec& spec, int history) {
  const auto& c = cfg.algo.cae;
  nets::CaeNetOptions o;
  o.obs_dim = spec.obs_dim;
  o.act_dim = spec.act_dim;
  o.history = history;
  o.hidden = cfg.algo.hidden;
  o.encoder.channels = c.channels;
  o.encoder.kernel_time = c.kernel_time;
  o.encoder.kernel_feature = c.kernel_feature;
  o.encoder.heads = c.heads;
  o.encoder.attention_layers = c.attention_layers;
  o.encoder.grid_tokens = c.tokens == "grid";
  o.encoder.positional = c.positional == "learned";
  o.encoder.max_pooling = c.pooling == "max";
  o.encoder.out = c.feature_dim;
  o.action_history = c.action_history && cfg.algo.name != "cae_td3_fo";
  o.variant = static_cast<int>(c.variant);
  CAERL_CHECK(c.channels % c.heads == 0, "algo.cae.heads (", c.heads, ") must divide algo.cae.channels (", c.channels,
              ")");
  CAERL_CHECK(o.variant == 0 || cfg.algo.name == "cae_td3", "algo.cae.variant applies to cae_td3 only (", cfg.algo.name,
              " has variant 0)");
  return o;
}

std::unique_ptr<Algorithm> make_cae_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history) {
  const nets::CaeNetOptions o = cae_net_options(cfg, spec, history);
  return make_td3_agent(
      cfg.algo.name, history, spec, [o] { return std::make_shared<nets::CaeActor>(o); },
      [o] { return std::make_shared<nets::CaeTwinCritic>(o); }, td3_options(cfg), static_cast<std::uint64_t>(cfg.seed));
}

}  // namespace caerl::algos
