// Walker2d-v4 (ENV_SPEC 2.2). The model keeps v4's asymmetric foot friction (0.9 right, 1.9 left).
#include "envs/planar_walker.h"
#include "envs/rules.h"
#include "envs/tasks.h"

namespace caerl::envs {

EnvSpec walker2d_spec() {
  EnvSpec s;
  s.id = "Walker2d-v4";
  s.replicates = "Gymnasium Walker2d-v4 (gym 0.24 - Gymnasium 1.x semantics)";
  s.obs_dim = 17;
  s.act_dim = 6;
  s.act_low.assign(6, -1.0);
  s.act_high.assign(6, 1.0);
  s.dt = 0.008;
  s.max_episode_steps = 1000;
  s.position = {0, 8};
  s.velocity = {8, 9};
  s.asset = "walker2d.xml";
  return s;
}

namespace {

class Walker2d final : public PlanarWalkerEnv {
 public:
  explicit Walker2d(const std::string& path) : PlanarWalkerEnv(walker2d_spec(), path, 4, 1) {}

 protected:
  bool is_healthy() const override { return rules::walker2d_healthy(data_->qpos); }
};

}  // namespace

std::unique_ptr<Env> make_walker2d(const std::string& model_path) { return std::make_unique<Walker2d>(model_path); }

}  // namespace caerl::envs
