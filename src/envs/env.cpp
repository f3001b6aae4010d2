#include "envs/env.h"

#include <cmath>
#include <cstring>
#include <string>

#include "core/error.h"

namespace caerl::envs {

Env::Env(EnvSpec spec) : obs_(static_cast<std::size_t>(spec.obs_dim)), spec_(std::move(spec)) {}

const std::vector<double>& Env::begin_episode() {
  elapsed_ = 0;
  done_ = false;
  ever_reset_ = true;
  return obs_;
}

const std::vector<double>& Env::reset() {
  reset_model(rng_, reset_noise_);
  return begin_episode();
}

const std::vector<double>& Env::reset_to_state(const std::vector<double>& state) {
  const auto expected = this->state().size();
  CAERL_CHECK(state.size() == expected, spec_.id, ": reset_to_state: state has ", state.size(), " entries, expected ",
              expected);
  set_model_state(state);
  return begin_episode();
}

namespace {
template <class T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
T take(const std::string& s, std::size_t& pos) {
  CAERL_CHECK(pos + sizeof(T) <= s.size(), "env state: truncated");
  T v;
  std::memcpy(&v, s.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}
}  // namespace

std::string Env::save_state() const {
  std::string s;
  put(s, static_cast<std::uint32_t>(spec_.id.size()));
  s += spec_.id;
  put(s, rng_.state());
  put(s, reset_noise_);
  put(s, done_);
  put(s, ever_reset_);
  put(s, elapsed_);
  put(s, static_cast<std::uint32_t>(obs_.size()));
  s.append(reinterpret_cast<const char*>(obs_.data()), obs_.size() * sizeof(double));
  const std::string model = save_model_state();
  put(s, static_cast<std::uint64_t>(model.size()));
  s += model;
  return s;
}

void Env::load_state(const std::string& bytes) {
  std::size_t pos = 0;
  const auto n = take<std::uint32_t>(bytes, pos);
  CAERL_CHECK(pos + n <= bytes.size() && bytes.compare(pos, n, spec_.id) == 0, spec_.id,
              ": saved env state belongs to another env");
  pos += n;
  rng_.set_state(take<Rng::State>(bytes, pos));
  reset_noise_ = take<bool>(bytes, pos);
  done_ = take<bool>(bytes, pos);
  ever_reset_ = take<bool>(bytes, pos);
  elapsed_ = take<int>(bytes, pos);
  const auto no = take<std::uint32_t>(bytes, pos);
  CAERL_CHECK(no == obs_.size() && pos + no * sizeof(double) <= bytes.size(), spec_.id,
              ": saved env state has a different observation size");
  std::memcpy(obs_.data(), bytes.data() + pos, no * sizeof(double));
  pos += no * sizeof(double);
  const auto nm = take<std::uint64_t>(bytes, pos);
  CAERL_CHECK(pos + nm == bytes.size(), spec_.id, ": saved env state is truncated");
  load_model_state(bytes.substr(pos));
}

void check_action(const EnvSpec& spec, int t, const double* action, std::size_t size) {
  CAERL_CHECK(size == static_cast<std::size_t>(spec.act_dim), spec.id, ": step ", t, ": action has ", size,
              " entries, expected ", spec.act_dim);
  for (std::size_t i = 0; i < size; ++i) {
    CAERL_CHECK(std::isfinite(action[i]), spec.id, ": step ", t, ": action[", i, "] is not finite (", action[i], ")");
  }
}

StepResult Env::step(const double* action, std::size_t size) {
  const int t = elapsed_ + 1;
  CAERL_CHECK(ever_reset_, spec_.id, ": step ", t, ": step() called before reset()");
  CAERL_CHECK(!done_, spec_.id, ": step ", t,
              ": step() called after the episode ended (terminated or truncated); call reset()");
  check_action(spec_, t, action, size);
  StepResult r = step_model(action);
  elapsed_ = t;
  r.truncated = elapsed_ >= spec_.max_episode_steps;
  done_ = r.terminated || r.truncated;
  return r;
}

}  // namespace caerl::envs
