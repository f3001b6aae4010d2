// The environment interface: Gymnasium semantics in C++ (reset/step, terminated vs truncated,
// time limit owned by the base class). Torch-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.h"

namespace caerl::envs {

// a contiguous index range [begin, begin + size) into the full observation
struct IndexRange {
  int begin = 0;
  int size = 0;
};

struct EnvSpec {
  std::string id;          // Gymnasium id, verbatim ("Hopper-v4")
  std::string replicates;  // what exactly it reproduces ("gymnasium 0.29.1 Hopper-v4")
  int obs_dim = 0;         // full observation
  int act_dim = 0;
  std::vector<double> act_low;  // actuator bounds (the env's own units)
  std::vector<double> act_high;
  double dt = 0.0;            // seconds per env step
  int max_episode_steps = 0;  // TimeLimit
  IndexRange position;        // ENV_SPEC section 2.5
  IndexRange velocity;
  std::string asset;  // MJCF file name, "" for pure C++ envs
};

struct StepResult {
  double reward = 0.0;
  bool terminated = false;  // the MDP ended: do not bootstrap
  bool truncated = false;   // the time limit hit: bootstrap
};

// an action for step t of the env `spec`: act_dim entries, each finite; throws caerl::Error naming
// the env, the step and the entry (Env::step in env units, AgentEnv::step before clipping)
void check_action(const EnvSpec& spec, int t, const double* action, std::size_t size);

class Env {
 public:
  explicit Env(EnvSpec spec);
  virtual ~Env() = default;
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  const EnvSpec& spec() const { return spec_; }
  const std::string& id() const { return spec_.id; }

  // seeds the reset-noise stream (Gymnasium's reset(seed=...))
  void seed(std::uint64_t seed) { rng_.reseed(seed); }
  // when false, reset starts from the exact initial state (qpos0, qvel0) with no noise
  void set_reset_noise(bool on) { reset_noise_ = on; }

  // starts an episode and returns the full observation [obs_dim]
  const std::vector<double>& reset();
  // one env step with an action in the env's own units [act_dim] (not clipped, as in Gymnasium);
  // throws caerl::Error naming env and step for a wrong size or a non-finite entry
  StepResult step(const double* action, std::size_t size);  // check_action(), then the model
  StepResult step(const std::vector<double>& action) { return step(action.data(), action.size()); }

  const std::vector<double>& observation() const { return obs_; }
  int elapsed_steps() const { return elapsed_; }
  bool episode_over() const { return done_; }

  // test hook (ENV_SPEC section 6.8): start an episode from this exact simulator state
  // (MuJoCo: qpos then qvel; Pendulum: theta, theta_dot)
  const std::vector<double>& reset_to_state(const std::vector<double>& state);
  virtual std::vector<double> state() const = 0;

  Rng& reset_rng() { return rng_; }

  // the complete dynamic state (simulator, episode counters, observation, reset-noise RNG), so
  // that a restored env continues bit for bit (checkpoints)
  std::string save_state() const;
  // throws caerl::Error when the bytes do not come from this env
  void load_state(const std::string& bytes);

 protected:
  // draws the initial state (no noise when `noise` is false) and writes obs_
  virtual void reset_model(Rng& rng, bool noise) = 0;
  virtual void set_model_state(const std::vector<double>& state) = 0;
  // advances by one env step and writes obs_; returns reward and termination (not truncation)
  virtual StepResult step_model(const double* action) = 0;
  virtual std::string save_model_state() const = 0;
  virtual void load_model_state(const std::string& bytes) = 0;

  std::vector<double> obs_;

 private:
  const std::vector<double>& begin_episode();

  EnvSpec spec_;
  Rng rng_;
  bool reset_noise_ = true;
  bool done_ = true;
  bool ever_reset_ = false;
  int elapsed_ = 0;
};

}  // namespace caerl::envs
