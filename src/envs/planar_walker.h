// Hopper-v4 and Walker2d-v4 share everything but the health rule (ENV_SPEC 2.1, 2.2): x velocity
// from qpos[0], observation qpos[1:] then qvel clipped to [-10, 10], reward
// forward_weight * x_vel + healthy_reward - ctrl_cost_weight * sum(a^2), healthy reward always paid.
#pragma once

#include <algorithm>

#include <mujoco/mujoco.h>

#include "envs/mujoco_env.h"

namespace caerl::envs {

class PlanarWalkerEnv : public MujocoEnv {
 public:
  using MujocoEnv::MujocoEnv;

 protected:
  static constexpr double kForwardRewardWeight = 1.0;
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kCtrlCostWeight = 1e-3;
  static constexpr double kResetNoiseScale = 5e-3;
  static constexpr double kObsVelocityClip = 10.0;

  // the health rule on the post-step state
  virtual bool is_healthy() const = 0;

  void add_reset_noise(Rng& rng, std::vector<double>& qpos, std::vector<double>& qvel) override {
    add_uniform_noise(rng, qpos, kResetNoiseScale);
    add_uniform_noise(rng, qvel, kResetNoiseScale);
  }

  void write_observation() override {
    const mjModel* m = model_.get();
    const mjData* d = data_.get();
    std::size_t k = 0;
    for (int i = 1; i < m->nq; ++i) obs_[k++] = d->qpos[i];
    for (int i = 0; i < m->nv; ++i) {
      obs_[k++] = std::clamp(d->qvel[i], -kObsVelocityClip, kObsVelocityClip);
    }
  }

  StepResult step_model(const double* action) override {
    const double x_before = data_->qpos[0];
    do_simulation(action);
    const double x_after = data_->qpos[0];
    const double x_velocity = (x_after - x_before) / dt();

    const double ctrl_cost = kCtrlCostWeight * numpy_sum_of_squares(action, static_cast<std::size_t>(model_->nu));
    const double forward_reward = kForwardRewardWeight * x_velocity;
    // v4 pays the healthy reward whenever terminate_when_unhealthy is on (the default): always
    const double rewards = forward_reward + kHealthyReward;

    StepResult r;
    r.reward = rewards - ctrl_cost;
    r.terminated = !is_healthy();
    write_observation();
    return r;
  }
};

}  // namespace caerl::envs
