#include "envs/mujoco_env.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <mutex>

#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include "core/error.h"

namespace caerl::envs {

void ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

namespace {
void mujoco_error(const char* msg) { throw Error("MuJoCo error", msg); }
void mujoco_warning(const char* msg) { spdlog::warn("MuJoCo warning: {}", msg); }
}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = mujoco_error;
    mju_user_warning = mujoco_warning;
  });
}

ModelPtr load_model(const std::string& path) {
  install_mujoco_handlers();
  std::array<char, 1024> err{};
  ModelPtr m(mj_loadXML(path.c_str(), nullptr, err.data(), static_cast<int>(err.size())));
  if (!m) throw Error("loading MuJoCo model '" + path + "'", err.data());
  if (err[0] != '\0') spdlog::warn("MuJoCo model '{}': {}", path, err.data());
  return m;
}

MujocoEnv::MujocoEnv(EnvSpec spec, const std::string& model_path, int frame_skip, int qpos_unobserved)
    : Env(std::move(spec)), model_(load_model(model_path)), frame_skip_(frame_skip) {
  const mjModel* m = model_.get();
  const EnvSpec& s = this->spec();
  CAERL_CHECK(s.obs_dim == s.position.size + s.velocity.size, id(), ": the spec's observation (", s.obs_dim,
              ") is not its position (", s.position.size, ") + velocity (", s.velocity.size, ") parts");
  CAERL_CHECK(m->nu == s.act_dim, id(), ": model '", model_path, "' has nu = ", m->nu, ", expected ", s.act_dim);
  // the observation writers read nq - qpos_unobserved + nv values into obs_dim entries
  CAERL_CHECK(m->nq - qpos_unobserved == s.position.size, id(), ": model '", model_path, "' has nq = ", m->nq,
              ", expected ", s.position.size + qpos_unobserved, " (", s.position.size, " observed qpos entries)");
  CAERL_CHECK(m->nv == s.velocity.size, id(), ": model '", model_path, "' has nv = ", m->nv, ", expected ",
              s.velocity.size);
  CAERL_CHECK(std::abs(dt() - s.dt) <= 1e-9 * s.dt, id(), ": model '", model_path, "' gives dt = timestep ",
              m->opt.timestep, " x frame_skip ", frame_skip_, " = ", dt(), ", expected ", s.dt);
  for (int i = 0; i < m->nu; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double lo = m->actuator_ctrlrange[2 * i], hi = m->actuator_ctrlrange[2 * i + 1];
    CAERL_CHECK(m->actuator_ctrllimited[i] && lo == s.act_low[k] && hi == s.act_high[k], id(), ": model '", model_path,
                "' actuator ", i, " has ctrlrange [", lo, ", ", hi, "]",
                m->actuator_ctrllimited[i] ? "" : " (not limited)", ", expected [", s.act_low[k], ", ", s.act_high[k],
                "]");
  }
  data_.reset(mj_makeData(m));
  // the initial state is read from a fresh mjData, as Gymnasium does (qpos0, zero velocities)
  init_qpos_.assign(data_->qpos, data_->qpos + m->nq);
  init_qvel_.assign(data_->qvel, data_->qvel + m->nv);
  qpos_buf_.resize(init_qpos_.size());
  qvel_buf_.resize(init_qvel_.size());
}

MujocoEnv::~MujocoEnv() = default;

double MujocoEnv::dt() const { return model_->opt.timestep * frame_skip_; }

int MujocoEnv::body_id(const char* name) const {
  const int bid = mj_name2id(model_.get(), mjOBJ_BODY, name);
  CAERL_CHECK(bid >= 0, id(), ": model has no body named '", name, "'");
  return bid;
}

std::vector<double> MujocoEnv::state() const {
  std::vector<double> s(data_->qpos, data_->qpos + model_->nq);
  s.insert(s.end(), data_->qvel, data_->qvel + model_->nv);
  return s;
}

void MujocoEnv::set_state(const double* qpos, const double* qvel) {
  mjModel* m = model_.get();
  mjData* d = data_.get();
  std::copy(qpos, qpos + m->nq, d->qpos);
  std::copy(qvel, qvel + m->nv, d->qvel);
  mj_forward(m, d);
}

void MujocoEnv::reset_model(Rng& rng, bool noise) {
  mj_resetData(model_.get(), data_.get());
  qpos_buf_ = init_qpos_;
  qvel_buf_ = init_qvel_;
  if (noise) add_reset_noise(rng, qpos_buf_, qvel_buf_);
  set_state(qpos_buf_.data(), qvel_buf_.data());
  write_observation();
}

void MujocoEnv::set_model_state(const std::vector<double>& state) {
  const auto nq = static_cast<std::size_t>(model_->nq);
  mj_resetData(model_.get(), data_.get());
  set_state(state.data(), state.data() + nq);
  write_observation();
}

// mjData keeps every array in one buffer (no pointers inside): the buffer plus the simulation
// time restore the state exactly, stale kinematics (Ant's xpos) and solver warm-start included
std::string MujocoEnv::save_model_state() const {
  std::string s(sizeof(double), '\0');
  std::memcpy(s.data(), &data_->time, sizeof(double));
  s.append(static_cast<const char*>(data_->buffer), static_cast<std::size_t>(data_->nbuffer));
  return s;
}

void MujocoEnv::load_model_state(const std::string& bytes) {
  CAERL_CHECK(bytes.size() == sizeof(double) + static_cast<std::size_t>(data_->nbuffer), id(),
              ": saved MuJoCo state has the wrong size (another model?)");
  std::memcpy(&data_->time, bytes.data(), sizeof(double));
  std::memcpy(data_->buffer, bytes.data() + sizeof(double), static_cast<std::size_t>(data_->nbuffer));
}

void MujocoEnv::do_simulation(const double* ctrl) {
  mjModel* m = model_.get();
  mjData* d = data_.get();
  std::copy(ctrl, ctrl + m->nu, d->ctrl);
  for (int i = 0; i < frame_skip_; ++i) mj_step(m, d);
  // Gymnasium v4 calls mj_rnePostConstraint here; it only fills cacc/cfrc_int/cfrc_ext, which no
  // observation or reward of ours reads (Ant's contact forces are off), and it does not change the
  // trajectory (ENV_SPEC section 7), so it runs only for tasks that need it
  if (post_constraint_) mj_rnePostConstraint(m, d);
}

void add_uniform_noise(Rng& rng, std::vector<double>& values, double scale) {
  for (double& v : values) v += rng.uniform(-scale, scale);
}

double numpy_sum(const double* x, std::size_t n) {
  // numpy's pairwise_sum: plain loop below 8 elements, 8 accumulators up to 128, recursive halves
  if (n < 8) {
    double s = 0.0;  // numpy starts from -0.0 (identical for sums of squares)
    for (std::size_t i = 0; i < n; ++i) s += x[i];
    return s;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = x[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (int j = 0; j < 8; ++j) r[j] += x[i + static_cast<std::size_t>(j)];
    }
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += x[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return numpy_sum(x, n2) + numpy_sum(x + n2, n - n2);
}

double numpy_sum_of_squares(const double* x, std::size_t n) {
  std::array<double, 64> sq{};
  CAERL_CHECK(n <= sq.size(), "numpy_sum_of_squares: at most 64 entries");
  for (std::size_t i = 0; i < n; ++i) sq[i] = x[i] * x[i];
  return numpy_sum(sq.data(), n);
}

}  // namespace caerl::envs
