// The MuJoCo base: owns mjModel/mjData (RAII), frame skip, set_state, and Gymnasium v4's
// MujocoEnv mechanics (ENV_SPEC section 1). Tasks implement observation, reward and termination.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "envs/env.h"

struct mjModel_;
struct mjData_;

namespace caerl::envs {

struct ModelDeleter {
  void operator()(mjModel_* m) const;
};
struct DataDeleter {
  void operator()(mjData_* d) const;
};
using ModelPtr = std::unique_ptr<mjModel_, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData_, DataDeleter>;

// loads and compiles an MJCF file; throws caerl::Error naming the path and MuJoCo's message
ModelPtr load_model(const std::string& path);

// routes MuJoCo's error and warning callbacks to caerl (errors throw caerl::Error, warnings are
// logged); idempotent. MuJoCo 2.2's default error handler waits for Enter: never let it run.
void install_mujoco_handlers();

class MujocoEnv : public Env {
 public:
  // qpos_unobserved: the leading qpos entries the observation leaves out (x, or x and y). The
  // model must fit the spec: nu, nq - qpos_unobserved and nv the spec's action, position and
  // velocity sizes, ctrlrange its action bounds, timestep x frame_skip its dt (a model given
  // through env.assets / CAERL_ASSETS that does not is an error naming the mismatch)
  MujocoEnv(EnvSpec spec, const std::string& model_path, int frame_skip, int qpos_unobserved);
  ~MujocoEnv() override;

  std::vector<double> state() const override;
  const mjModel_* model() const { return model_.get(); }
  const mjData_* data() const { return data_.get(); }
  int frame_skip() const { return frame_skip_; }

 protected:
  void reset_model(Rng& rng, bool noise) override;
  void set_model_state(const std::vector<double>& state) override;
  std::string save_model_state() const override;
  void load_model_state(const std::string& bytes) override;

  // draws the reset noise into qpos/qvel (all qpos first, then all qvel), starting from init
  virtual void add_reset_noise(Rng& rng, std::vector<double>& qpos, std::vector<double>& qvel) = 0;
  // builds obs_ from the current mjData
  virtual void write_observation() = 0;

  // Gymnasium's set_state: copy qpos/qvel, then mj_forward
  void set_state(const double* qpos, const double* qvel);
  // Gymnasium's do_simulation: raw ctrl, frame_skip x mj_step, then mj_rnePostConstraint if
  // post_constraint_ is set
  void do_simulation(const double* ctrl);

  // dt as Gymnasium computes it: opt.timestep * frame_skip
  double dt() const;
  int body_id(const char* name) const;

  ModelPtr model_;
  DataPtr data_;
  bool post_constraint_ = false;  // set by tasks that read cfrc_ext (contact forces)
  std::vector<double> init_qpos_;
  std::vector<double> init_qvel_;

 private:
  int frame_skip_;
  std::vector<double> qpos_buf_, qvel_buf_;
};

// the uniform reset noise used by Hopper, Walker2d and InvertedPendulum
void add_uniform_noise(Rng& rng, std::vector<double>& values, double scale);

// numpy's np.sum over a contiguous float64 array (pairwise summation, ENV_SPEC section 1),
// so that sums of squared actions match Gymnasium to the bit
double numpy_sum(const double* x, std::size_t n);
double numpy_sum_of_squares(const double* x, std::size_t n);

}  // namespace caerl::envs
