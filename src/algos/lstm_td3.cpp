// lstm_td3 (Meng et al. 2021): the one TD3 core with LSTM-TD3's networks (nets/lstm_td3.h),
// sized by algo.lstm.* (algo.hidden is not used).
#include "nets/lstm_td3.h"

#include <memory>

#include "algos/td3_core.h"
#include "config/schema.h"
#include "core/error.h"

namespace caerl::algos {

std::unique_ptr<Algorithm> make_lstm_td3(const config::RunConfig& cfg, const AlgoSpec& spec, int history) {
  const config::LstmTd3Config& l = cfg.algo.lstm;
  nets::LstmTd3NetOptions actor;
  actor.obs_dim = spec.obs_dim;
  actor.act_dim = spec.act_dim;
  actor.pre_lstm = l.pre_lstm;
  actor.lstm_hidden = l.lstm_hidden;
  actor.lstm_layers = l.lstm_layers;
  actor.after_lstm = l.after_lstm;
  actor.current = l.current;
  actor.post = l.post;
  actor.past_actions = l.actor_past_actions;
  nets::LstmTd3NetOptions critic = actor;
  critic.past_actions = l.critic_past_actions;
  return make_td3_agent(
      cfg.algo.name, history, spec, [actor] { return std::make_shared<nets::LstmTd3Actor>(actor); },
      [critic] { return std::make_shared<nets::LstmTd3TwinCritic>(critic); }, td3_options(cfg),
      static_cast<std::uint64_t>(cfg.seed));
}

}  // namespace caerl::algos
