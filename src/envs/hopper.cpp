// Hopper-v4 (ENV_SPEC 2.1).
#include "envs/planar_walker.h"
#include "envs/rules.h"
#include "envs/tasks.h"

namespace caerl::envs {

EnvSpec hopper_spec() {
  EnvSpec s;
  s.id = "Hopper-v4";
  s.replicates = "Gymnasium Hopper-v4 (gym 0.24 - Gymnasium 1.x semantics)";
  s.obs_dim = 11;
  s.act_dim = 3;
  s.act_low.assign(3, -1.0);
  s.act_high.assign(3, 1.0);
  s.dt = 0.008;
  s.max_episode_steps = 1000;
  s.position = {0, 5};
  s.velocity = {5, 6};
  s.asset = "hopper.xml";
  return s;
}

namespace {

class Hopper final : public PlanarWalkerEnv {
 public:
  explicit Hopper(const std::string& path) : PlanarWalkerEnv(hopper_spec(), path, 4, 1) {}

 protected:
  bool is_healthy() const override { return rules::hopper_healthy(data_->qpos, model_->nq, data_->qvel, model_->nv); }
};

}  // namespace

std::unique_ptr<Env> make_hopper(const std::string& model_path) { return std::make_unique<Hopper>(model_path); }

}  // namespace caerl::envs
