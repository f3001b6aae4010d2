// The algorithm ids, torch-free (the config layer validates against them; algos/registry.cpp
// must provide a factory for each).
#pragma once

#include <string>
#include <vector>

namespace caerl::algos {

const std::vector<std::string>& algo_ids();

// the algorithms built on the CAE history encoder (algo.cae.* applies to them)
bool uses_cae_encoder(const std::string& algo);

// the algorithms whose two critics share nothing (nets::TwinCriticBase::independent()), so that
// train.critic_threads: 2 can run them concurrently; LSTM-TD3 stacks its two critics in one
// module and RMF's share their RNN (the networks' own answer is checked against this list by
// tests/algos/td3_core_test.cpp)
bool has_independent_critics(const std::string& algo);

// the algorithms trained by the one TD3 update of algos/td3_core (nets::ActorBase actors, so
// algo.policy_pre_activation_weight applies); RMF has its own sequence update
bool uses_td3_core(const std::string& algo);

// why `algo` cannot run with algo.history = `history` (>= 0), "" when it can: td3 sees the current
// observation only, rmf keeps the past in its RNN state, lstm_td3 needs at least one past step.
// The config layer reports it at the key's file:line; history_length() checks it again when an
// agent is built
std::string history_problem(const std::string& algo, long long history);

}  // namespace caerl::algos
