// Pendulum-v1 (ENV_SPEC 3), pure C++. theta = 0 is upright; theta is stored unwrapped.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "envs/tasks.h"

namespace caerl::envs {

EnvSpec pendulum_spec() {
  EnvSpec s;
  s.id = "Pendulum-v1";
  s.replicates = "Gymnasium Pendulum-v1 (gym 0.21 - Gymnasium 1.x semantics, g = 10)";
  s.obs_dim = 3;
  s.act_dim = 1;
  s.act_low.assign(1, -2.0);
  s.act_high.assign(1, 2.0);
  s.dt = 0.05;
  s.max_episode_steps = 200;
  s.position = {0, 2};
  s.velocity = {2, 1};
  return s;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

class Pendulum final : public Env {
 public:
  Pendulum() : Env(pendulum_spec()) {}

  std::vector<double> state() const override { return {theta_, theta_dot_}; }

 protected:
  static constexpr double kMaxSpeed = 8.0;   // rad/s
  static constexpr double kMaxTorque = 2.0;  // N m
  static constexpr double kDt = 0.05;        // s
  static constexpr double kG = 10.0;         // m/s^2 (Gymnasium's default, not 9.81)
  static constexpr double kM = 1.0;          // kg
  static constexpr double kL = 1.0;          // m

  void reset_model(Rng& rng, bool noise) override {
    // noise-free reset: the centre of the reset distribution, as for the MuJoCo envs
    theta_ = noise ? rng.uniform(-kPi, kPi) : 0.0;
    theta_dot_ = noise ? rng.uniform(-1.0, 1.0) : 0.0;
    write_observation();
  }

  void set_model_state(const std::vector<double>& state) override {
    theta_ = state[0];
    theta_dot_ = state[1];
    write_observation();
  }

  std::string save_model_state() const override {
    std::string s(2 * sizeof(double), '\0');
    std::memcpy(s.data(), &theta_, sizeof(double));
    std::memcpy(s.data() + sizeof(double), &theta_dot_, sizeof(double));
    return s;
  }
  void load_model_state(const std::string& bytes) override {
    CAERL_CHECK(bytes.size() == 2 * sizeof(double), "Pendulum-v1: saved state has the wrong size");
    std::memcpy(&theta_, bytes.data(), sizeof(double));
    std::memcpy(&theta_dot_, bytes.data() + sizeof(double), sizeof(double));
  }

  StepResult step_model(const double* action) override {
    const double u = std::clamp(action[0], -kMaxTorque, kMaxTorque);
    const double th = angle_normalize(theta_);
    const double cost = th * th + 0.1 * (theta_dot_ * theta_dot_) + 0.001 * (u * u);

    double new_theta_dot = theta_dot_ + (3.0 * kG / (2.0 * kL) * std::sin(theta_) + 3.0 / (kM * kL * kL) * u) * kDt;
    new_theta_dot = std::clamp(new_theta_dot, -kMaxSpeed, kMaxSpeed);
    theta_ = theta_ + new_theta_dot * kDt;  // semi-implicit Euler with the clipped velocity
    theta_dot_ = new_theta_dot;
    write_observation();

    StepResult r;
    r.reward = -cost;
    r.terminated = false;
    return r;
  }

 private:
  // ((x + pi) mod 2 pi) - pi with a non-negative remainder, as numpy's %
  static double angle_normalize(double x) {
    const double two_pi = 2.0 * kPi;
    double r = std::fmod(x + kPi, two_pi);
    if (r < 0) r += two_pi;
    return r - kPi;
  }

  // Gymnasium's observation is float32: round each entry the same way
  void write_observation() {
    obs_[0] = static_cast<double>(static_cast<float>(std::cos(theta_)));
    obs_[1] = static_cast<double>(static_cast<float>(std::sin(theta_)));
    obs_[2] = static_cast<double>(static_cast<float>(theta_dot_));
  }

  double theta_ = 0.0;
  double theta_dot_ = 0.0;
};

}  // namespace

std::unique_ptr<Env> make_pendulum(const std::string& /*model_path*/) { return std::make_unique<Pendulum>(); }

}  // namespace caerl::envs
