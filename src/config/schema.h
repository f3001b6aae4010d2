// The typed configuration of one run. Torch-free. Each struct lists its fields once, in
// declaration order, in visit(): the YAML reader, the writer (`caerl print-config`, the resolved
// config.yaml of a run) and the docs all walk that one list.
//
// A visitor V provides
//   v.field(name, ref, doc)                  any field
//   v.field(name, ref, doc, check)           with a range / choice check (config/checks.h)
//   v.section(name, sub_struct, doc)         a nested struct (its own visit())
// Field types: bool, std::int64_t, double, std::string, std::vector<std::int64_t>,
// std::optional<T> of those (absent = "auto", resolved by resolve()).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/checks.h"

namespace caerl::config {

struct EnvConfig {
  std::string id = "Pendulum-v1";
  std::string obs = "full";
  std::string assets;  // "" = $CAERL_ASSETS or built-in

  template <class V>
  void visit(V& v) {
    v.field("id", id, "environment id, Gymnasium's verbatim (caerl envs)", one_of_env_ids());
    v.field("obs", obs, "observation model: full|position|velocity[+flicker:P][+noise:S][+missing:P]",
            observation_model());
    v.field("assets", assets, "directory of the MJCF assets (empty: $CAERL_ASSETS or built-in)");
  }
};

// the CAE history encoder of CAE-TD3 (docs/algorithms/cae_td3.md)
struct CaeConfig {
  std::int64_t channels = 32;       // C: channels per grid cell after the pointwise conv
  std::int64_t kernel_time = 3;     // depthwise conv along time (each filter sees one column)
  std::int64_t kernel_feature = 3;  // depthwise conv along the feature axis (one row)
  std::int64_t heads = 4;           // attention heads (channels % heads == 0)
  std::int64_t attention_layers = 1;
  std::string tokens = "grid";         // grid: T*D tokens (both axes); time: T tokens
  std::string positional = "learned";  // learned | none
  std::string pooling = "mean";        // mean | max over tokens
  std::int64_t feature_dim = 64;       // the compact history feature (Linear + LayerNorm)
  bool action_history = true;          // false: CAE-TD3-FO (observation history only)
  std::int64_t variant = 0;            // 0: the paper's main design; 1-3: appendix variants

  template <class V>
  void visit(V& v) {
    v.field("channels", channels, "channels per grid cell (C) after the pointwise convolution", positive());
    v.field("kernel_time", kernel_time, "kernel of the depthwise convolution along time", positive());
    v.field("kernel_feature", kernel_feature, "kernel of the depthwise convolution along features", positive());
    v.field("heads", heads, "attention heads; must divide channels", positive());
    v.field("attention_layers", attention_layers, "self-attention blocks", positive());
    v.field("tokens", tokens, "attention tokens: grid (every time x feature cell) or time (one per step)",
            one_of({"grid", "time"}));
    v.field("positional", positional, "positional information: learned embedding or none", one_of({"learned", "none"}));
    v.field("pooling", pooling, "pooling over tokens to one vector", one_of({"mean", "max"}));
    v.field("feature_dim", feature_dim, "size of the history feature (Linear + LayerNorm after pooling)", positive());
    v.field("action_history", action_history, "critics encode past actions (false: CAE-TD3-FO); variant 0 only");
    v.field("variant", variant,
            "0: main design; 1: one joint obs-action encoder in each network; 2: actor emits "
            "N+1 actions, no action encoder; 3: as 2 with the actor emitting a_t only, critic without action history",
            in_range(0.0, 3.0));
  }
};

// LSTM-TD3 (Meng et al. 2021), sizes of its reference code's command line
struct LstmTd3Config {
  std::vector<std::int64_t> pre_lstm = {128};
  std::int64_t lstm_hidden = 128;
  std::int64_t lstm_layers = 1;
  std::vector<std::int64_t> after_lstm = {};
  std::vector<std::int64_t> current = {128, 128};
  std::vector<std::int64_t> post = {128};
  bool actor_past_actions = true;
  bool critic_past_actions = false;

  template <class V>
  void visit(V& v) {
    v.field("pre_lstm", pre_lstm, "Linear+ReLU layers before the LSTM", each_positive());
    v.field("lstm_hidden", lstm_hidden, "LSTM hidden size", positive());
    v.field("lstm_layers", lstm_layers, "LSTM layers", positive());
    v.field("after_lstm", after_lstm, "Linear+ReLU layers after the LSTM", each_positive());
    v.field("current", current, "Linear+ReLU layers on the current observation (and action)", each_positive());
    v.field("post", post, "Linear+ReLU layers after combining memory and current feature", each_positive());
    v.field("actor_past_actions", actor_past_actions, "the actor's history holds (o, a) pairs");
    v.field("critic_past_actions", critic_past_actions,
            "the critics' history holds (o, a) pairs (reference code: false; see docs/algorithms/lstm_td3.md)");
  }
};

// RMF: Ni et al.'s recurrent model-free TD3, "separate" actor and critic
struct RmfConfig {
  std::string rnn = "gru";  // gru | lstm
  std::int64_t hidden = 128;
  std::int64_t obs_embed = 32;
  std::int64_t action_embed = 16;  // 0 removes the previous action from the RNN input
  std::int64_t reward_embed = 16;  // 0 removes the previous reward
  std::int64_t shortcut = 32;      // actor's current-observation shortcut
  std::vector<std::int64_t> heads = {256, 256};
  std::int64_t seq_len = 64;     // sampled subsequence length
  bool actor_loss_min_q = true;  // -min(Q1, Q2) as in pomdp-baselines (false: -Q1)

  template <class V>
  void visit(V& v) {
    v.field("rnn", rnn, "recurrent cell", one_of({"gru", "lstm"}));
    v.field("hidden", hidden, "RNN hidden size", positive());
    v.field("obs_embed", obs_embed, "observation embedding size", positive());
    v.field("action_embed", action_embed, "previous-action embedding size (0: not an input)", at_least(0));
    v.field("reward_embed", reward_embed, "previous-reward embedding size (0: not an input)", at_least(0));
    v.field("shortcut", shortcut, "actor's current-observation shortcut size", positive());
    v.field("heads", heads, "hidden sizes of the policy and Q heads", each_positive());
    v.field("seq_len", seq_len, "length of the sampled training subsequences", in_range(1.0, 1e5));
    v.field("actor_loss_min_q", actor_loss_min_q, "actor loss -min(Q1, Q2) (pomdp-baselines) instead of -Q1");
  }
};

struct AlgoConfig {
  std::string name = "td3";
  // network
  std::vector<std::int64_t> hidden = {256, 256};
  // history length N: the agent sees o_{t-N..t}; -1 = the algorithm's default (fw_td3: 2)
  std::int64_t history = -1;
  // TD3
  double gamma = 0.99;
  double tau = 0.005;
  double actor_lr = 3e-4;
  double critic_lr = 3e-4;
  double policy_noise = 0.2;
  double noise_clip = 0.5;
  std::int64_t policy_delay = 2;
  double exploration_noise = 0.1;
  // rlkit's policy_pre_activation_weight: w * mean_b sum_k u_bk^2 of the actor's tanh
  // pre-activations u joins the actor loss (TD3-core actors; cae_td3 / cae_td3_fo presets set it)
  double policy_pre_activation_weight = 0.0;
  CaeConfig cae;
  LstmTd3Config lstm;
  RmfConfig rmf;

  template <class V>
  void visit(V& v) {
    v.field("name", name, "algorithm id (caerl algos)", one_of_algo_ids());
    v.field("hidden", hidden, "hidden layer sizes of the actor and critic MLPs", each_positive());
    v.field("history", history, "history length N (the agent sees the last N+1 observations); -1: algorithm default",
            in_range(-1.0, 10000.0));
    v.field("gamma", gamma, "discount factor", in_range(0.0, 1.0, Bounds::kClosed));
    v.field("tau", tau, "Polyak averaging rate of the target networks", in_range(0.0, 1.0, Bounds::kLeftOpen));
    v.field("actor_lr", actor_lr, "Adam learning rate of the actor", positive());
    v.field("critic_lr", critic_lr, "Adam learning rate of the critics", positive());
    v.field("policy_noise", policy_noise, "std of the target policy smoothing noise", at_least(0.0));
    v.field("noise_clip", noise_clip, "clip of the target policy smoothing noise", at_least(0.0));
    v.field("policy_delay", policy_delay, "critic updates per actor and target update", in_range(1.0, 1e6));
    v.field("exploration_noise", exploration_noise, "std of the Gaussian exploration noise", at_least(0.0));
    v.field("policy_pre_activation_weight", policy_pre_activation_weight,
            "weight of mean_b sum_k u^2 over the actor's tanh pre-activations u in the actor loss "
            "(keeps the tanh out of saturation; not rmf)",
            at_least(0.0));
    v.section("cae", cae, "CAE history encoder (cae_td3, cae_td3_fo)");
    v.section("lstm", lstm, "LSTM-TD3 networks (lstm_td3)");
    v.section("rmf", rmf, "recurrent model-free TD3 networks (rmf)");
  }
};

struct BufferConfig {
  std::int64_t capacity = 1'000'000;
  // how windows are built at episode starts: zero_pad (zeros + mask, LSTM-TD3) or random_prefix
  // (Algorithm 1 of the CAE-TD3 paper: the first N steps of each episode are random actions)
  std::string episode_start = "zero_pad";

  template <class V>
  void visit(V& v) {
    v.field("capacity", capacity, "replay capacity in environment steps", in_range(1.0, 1e12));
    v.field("episode_start", episode_start,
            "episode-start windows: zero_pad (zeros + mask) or random_prefix (first N steps random)",
            one_of({"zero_pad", "random_prefix"}));
  }
};

struct TrainConfig {
  std::int64_t total_steps = 1'000'000;
  // uniform-random steps before the policy acts; absent = 1,000 for Pendulum-v1 and
  // InvertedPendulum-v4, else 25,000 (reference TD3)
  std::optional<std::int64_t> start_steps;
  std::int64_t batch_size = 256;
  std::int64_t threads = 1;
  std::int64_t critic_threads = 1;
  std::int64_t checkpoint_every = 50'000;
  std::int64_t log_every = 1'000;

  template <class V>
  void visit(V& v) {
    v.field("total_steps", total_steps, "environment steps of training", positive());
    v.field("start_steps", start_steps,
            "uniform-random steps before the policy acts (auto: 1000 for the pendulums, else 25000; "
            "rmf: 10 episodes at the time limit, 2000 on Pendulum-v1, else 10000)",
            at_least(0));
    v.field("batch_size", batch_size, "minibatch size of each update", in_range(1.0, 1e6));
    v.field("threads", threads, "torch intra-op threads (1 is fastest on small CPUs)", in_range(1.0, 1024.0));
    v.field("critic_threads", critic_threads,
            "1, or 2: the twin critics run concurrently on two threads (td3, fw_td3, cae_td3, "
            "cae_td3_fo; the same results bit for bit; the run then uses 2 x threads cores)",
            in_range(1.0, 2.0));
    v.field("checkpoint_every", checkpoint_every, "environment steps between checkpoints", positive());
    v.field("log_every", log_every, "environment steps between progress lines", positive());
  }
};

struct EvalConfig {
  std::int64_t every = 5'000;
  std::int64_t episodes = 10;

  template <class V>
  void visit(V& v) {
    v.field("every", every, "environment steps between deterministic evaluations", positive());
    v.field("episodes", episodes, "episodes per evaluation", in_range(1.0, 1e6));
  }
};

struct RunConfig {
  std::int64_t seed = 0;
  std::string experiment = "default";
  EnvConfig env;
  AlgoConfig algo;
  BufferConfig buffer;
  TrainConfig train;
  EvalConfig eval;

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, "run seed; every random stream is derived from it", at_least(0));
    v.field("experiment", experiment, "experiment name: runs/<experiment>/<env>__<algo>__s<seed>/", identifier());
    v.section("env", env, "environment and observation model");
    v.section("algo", algo, "algorithm and its hyperparameters");
    v.section("buffer", buffer, "replay buffer");
    v.section("train", train, "training loop");
    v.section("eval", eval, "evaluation");
  }
};

// fills every "auto" field from the others (start_steps from the env id, ...); idempotent
void resolve(RunConfig& c);

// field by field (through to_yaml() of config/yaml_reader.h, so NaN equals NaN)
bool operator==(const RunConfig& a, const RunConfig& b);
bool operator!=(const RunConfig& a, const RunConfig& b);

// the cores one run keeps busy: train.threads on each of its train.critic_threads threads
inline std::int64_t cores_per_run(const RunConfig& c) { return c.train.threads * c.train.critic_threads; }

// every field's key path in visit order: "seed", "experiment", "env.id", ..., "eval.episodes"
std::vector<std::string> field_paths();

}  // namespace caerl::config
