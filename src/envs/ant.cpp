// Ant-v4 (ENV_SPEC 2.3): default options (no contact forces in obs or reward).
#include <mujoco/mujoco.h>

#include "envs/mujoco_env.h"
#include "envs/rules.h"
#include "envs/tasks.h"

namespace caerl::envs {

EnvSpec ant_spec() {
  EnvSpec s;
  s.id = "Ant-v4";
  s.replicates = "Gymnasium Ant-v4 (gym 0.24 - Gymnasium 1.x semantics, use_contact_forces=False)";
  s.obs_dim = 27;
  s.act_dim = 8;
  s.act_low.assign(8, -1.0);
  s.act_high.assign(8, 1.0);
  s.dt = 0.05;
  s.max_episode_steps = 1000;
  s.position = {0, 13};
  s.velocity = {13, 14};
  s.asset = "ant.xml";
  return s;
}

namespace {

class Ant final : public MujocoEnv {
 public:
  explicit Ant(const std::string& path) : MujocoEnv(ant_spec(), path, 5, 2), torso_(body_id("torso")) {}

 protected:
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kCtrlCostWeight = 0.5;
  static constexpr double kResetNoiseScale = 0.1;

  void add_reset_noise(Rng& rng, std::vector<double>& qpos, std::vector<double>& qvel) override {
    add_uniform_noise(rng, qpos, kResetNoiseScale);               // all 15, quaternion included
    for (double& v : qvel) v += kResetNoiseScale * rng.normal();  // Gaussian, not uniform
  }

  void write_observation() override {
    const mjData* d = data_.get();
    std::size_t k = 0;
    for (int i = 2; i < model_->nq; ++i) obs_[k++] = d->qpos[i];
    for (int i = 0; i < model_->nv; ++i) obs_[k++] = d->qvel[i];  // no clipping in Ant
  }

  StepResult step_model(const double* action) override {
    // x velocity from the torso body frame origin as left by the last kinematics pass (no refresh)
    const double x_before = data_->xpos[3 * torso_];
    do_simulation(action);
    const double x_after = data_->xpos[3 * torso_];
    const double x_velocity = (x_after - x_before) / dt();

    const double ctrl_cost = kCtrlCostWeight * numpy_sum_of_squares(action, 8);
    const double rewards = x_velocity + kHealthyReward;  // healthy reward always paid in v4

    StepResult r;
    r.reward = rewards - ctrl_cost;
    r.terminated = !rules::ant_healthy(data_->qpos, model_->nq, data_->qvel, model_->nv);
    write_observation();
    return r;
  }

 private:
  int torso_;
};

}  // namespace

std::unique_ptr<Env> make_ant(const std::string& model_path) { return std::make_unique<Ant>(model_path); }

}  // namespace caerl::envs
