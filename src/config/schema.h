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
    v.field("obs", obs,
            "observation model: full|position|velocity[+flicker:P][+noise:S][+missing:P]",
            observation_model());
    v.field("assets", assets, "directory of the MJCF assets (empty: $CAERL_ASSETS or built-in)");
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

  template <class V>
  void visit(V& v) {
    v.field("name", name, "algorithm id (caerl algos)", one_of_algo_ids());
    v.field("hidden", hidden, "hidden layer sizes of the actor and critic MLPs", each_positive());
    v.field("history", history,
            "history length N (the agent sees the last N+1 observations); -1: algorithm default",
            at_least(-1));
    v.field("gamma", gamma, "discount factor", in_range(0.0, 1.0, Bounds::kClosed));
    v.field("tau", tau, "Polyak averaging rate of the target networks",
            in_range(0.0, 1.0, Bounds::kLeftOpen));
    v.field("actor_lr", actor_lr, "Adam learning rate of the actor", positive());
    v.field("critic_lr", critic_lr, "Adam learning rate of the critics", positive());
    v.field("policy_noise", policy_noise, "std of the target policy smoothing noise", at_least(0.0));
    v.field("noise_clip", noise_clip, "clip of the target policy smoothing noise", at_least(0.0));
    v.field("policy_delay", policy_delay, "critic updates per actor and target update", at_least(1));
    v.field("exploration_noise", exploration_noise, "std of the Gaussian exploration noise",
            at_least(0.0));
  }
};

struct BufferConfig {
  std::int64_t capacity = 1'000'000;
  // how windows are built at episode starts: zero_pad (zeros + mask, LSTM-TD3) or random_prefix
  // (Algorithm 1 of the CAE-TD3 paper: the first N steps of each episode are random actions)
  std::string episode_start = "zero_pad";

  template <class V>
  void visit(V& v) {
    v.field("capacity", capacity, "replay capacity in environment steps", positive());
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
  std::int64_t checkpoint_every = 50'000;
  std::int64_t log_every = 1'000;

  template <class V>
  void visit(V& v) {
    v.field("total_steps", total_steps, "environment steps of training", positive());
    v.field("start_steps", start_steps,
            "uniform-random steps before the policy acts (auto: 1000 for the pendulums, else 25000)",
            at_least(0));
    v.field("batch_size", batch_size, "minibatch size of each update", positive());
    v.field("threads", threads, "torch intra-op threads (1 is fastest on small CPUs)", positive());
    v.field("checkpoint_every", checkpoint_every, "environment steps between checkpoints",
            positive());
    v.field("log_every", log_every, "environment steps between progress lines", positive());
  }
};

struct EvalConfig {
  std::int64_t every = 5'000;
  std::int64_t episodes = 10;

  template <class V>
  void visit(V& v) {
    v.field("every", every, "environment steps between deterministic evaluations", positive());
    v.field("episodes", episodes, "episodes per evaluation", positive());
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
    v.field("experiment", experiment, "experiment name: runs/<experiment>/<env>__<algo>__s<seed>/",
            identifier());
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

// every field's key path in visit order: "seed", "experiment", "env.id", ..., "eval.episodes"
std::vector<std::string> field_paths();

}  // namespace caerl::config
