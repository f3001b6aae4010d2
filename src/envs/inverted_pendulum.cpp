// InvertedPendulum-v4 (ENV_SPEC 2.4).
#include <mujoco/mujoco.h>

#include "envs/mujoco_env.h"
#include "envs/rules.h"
#include "envs/tasks.h"

namespace caerl::envs {

EnvSpec inverted_pendulum_spec() {
  EnvSpec s;
  s.id = "InvertedPendulum-v4";
  s.replicates = "Gymnasium InvertedPendulum-v4 (gym 0.24 - Gymnasium 1.x semantics)";
  s.obs_dim = 4;
  s.act_dim = 1;
  s.act_low.assign(1, -3.0);
  s.act_high.assign(1, 3.0);
  s.dt = 0.04;
  s.max_episode_steps = 1000;
  s.position = {0, 2};
  s.velocity = {2, 2};
  s.asset = "inverted_pendulum.xml";
  return s;
}

namespace {

class InvertedPendulum final : public MujocoEnv {
 public:
  explicit InvertedPendulum(const std::string& path) : MujocoEnv(inverted_pendulum_spec(), path, 2, 0) {}

 protected:
  static constexpr double kResetNoiseScale = 0.01;

  void add_reset_noise(Rng& rng, std::vector<double>& qpos, std::vector<double>& qvel) override {
    add_uniform_noise(rng, qpos, kResetNoiseScale);
    add_uniform_noise(rng, qvel, kResetNoiseScale);
  }

  void write_observation() override {
    const mjData* d = data_.get();
    obs_[0] = d->qpos[0];
    obs_[1] = d->qpos[1];
    obs_[2] = d->qvel[0];
    obs_[3] = d->qvel[1];
  }

  StepResult step_model(const double* action) override {
    do_simulation(action);
    write_observation();
    StepResult r;
    r.reward = 1.0;  // v4: paid on every step, the terminating one included
    r.terminated = rules::inverted_pendulum_terminated(obs_.data());
    return r;
  }
};

}  // namespace

std::unique_ptr<Env> make_inverted_pendulum(const std::string& model_path) {
  return std::make_unique<InvertedPendulum>(model_path);
}

}  // namespace caerl::envs
