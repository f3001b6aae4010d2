// lstm_td3 (Meng et al. 2021): the one TD3 core with LSTM-TD3's networks (nets/lstm_td3.h),
// sized by algo.lstm.* (algo.hidden is not used).
#include "nets/lstm_td3.h"

#include <memory>

#include "algos/descriptor.h"
#include "algos/td3_core.h"
#include "config/schema.h"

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

Descriptor lstm_td3_descriptor() {
  constexpr int kHistory = 5;  // memory length 5 (the reference command line)
  Descriptor d;
  d.traits.id = "lstm_td3";
  d.traits.summary = "TD3 with an LSTM over the last N steps beside the current observation (Meng et al. 2021)";
  d.traits.default_history = kHistory;
  // the LSTM-TD3 reference code: memory length 5, lr 1e-3, batch 100, 10,000 random start steps;
  // TD3 noise settings as ours
  d.traits.preset = "algo: {history: " + std::to_string(kHistory) +
                    ", actor_lr: 0.001, critic_lr: 0.001}\n"
                    "train: {batch_size: 100, start_steps: 10000}\n"
                    "buffer: {episode_start: zero_pad}\n";
  d.traits.independent_critics = false;  // its two critics are one stacked module
  d.traits.td3_core = true;
  d.traits.history_problem = [](long long h) { return h < 1 ? "lstm_td3 needs a history of at least 1 step" : ""; };
  d.make = make_lstm_td3;
  // its own script (scripts/bench/lstm_td3_update.py): histories of N steps, the reference sizes
  d.python = {"lstm_td3_update.py", "lstm_td3", [](const PythonReferenceInput& in, std::string*) {
                return "--obs-dim " + std::to_string(in.obs_dim) + " --act-dim " + std::to_string(in.act_dim) +
                       " --batch " + std::to_string(in.batch) + " --history " + std::to_string(in.history);
              }};
  return d;
}

}  // namespace caerl::algos
