// The acting-time window: the last N + 1 observations and the last N actions, laid out exactly as
// a Batch row (oldest first, zeros + mask 0 before the episode start).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace caerl::buffer {

class HistoryWindow {
 public:
  HistoryWindow(int history, int obs_dim, int act_dim)
      : W_(history + 1),
        D_(obs_dim),
        A_(act_dim),
        obs_(static_cast<std::size_t>(W_ * D_)),
        past_act_(static_cast<std::size_t>(history * A_)),
        mask_(static_cast<std::size_t>(W_)) {}

  // an episode begins with o_0
  template <class T>
  void reset(const T* obs0) {
    std::fill(obs_.begin(), obs_.end(), 0.0f);
    std::fill(past_act_.begin(), past_act_.end(), 0.0f);
    std::fill(mask_.begin(), mask_.end(), 0.0f);
    set_last(obs0);
    mask_.back() = 1.0f;
  }

  // after taking a_t and observing o_{t+1}
  template <class T>
  void push(const float* action, const T* next_obs) {
    const auto D = static_cast<std::size_t>(D_), A = static_cast<std::size_t>(A_);
    std::copy(obs_.begin() + static_cast<long>(D), obs_.end(), obs_.begin());
    std::copy(mask_.begin() + 1, mask_.end(), mask_.begin());
    mask_.back() = 1.0f;
    set_last(next_obs);
    if (!past_act_.empty()) {
      std::copy(past_act_.begin() + static_cast<long>(A), past_act_.end(), past_act_.begin());
      std::copy(action, action + A, past_act_.end() - static_cast<long>(A));
    }
  }

  const float* obs() const { return obs_.data(); }
  const float* past_act() const { return past_act_.data(); }
  const float* mask() const { return mask_.data(); }
  int window() const { return W_; }

  std::string save() const {
    std::string s;
    auto put = [&s](const std::vector<float>& v) {
      s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    };
    put(obs_);
    put(past_act_);
    put(mask_);
    return s;
  }
  bool load(const std::string& s) {
    const std::size_t n = (obs_.size() + past_act_.size() + mask_.size()) * sizeof(float);
    if (s.size() != n) return false;
    std::size_t pos = 0;
    for (auto* v : {&obs_, &past_act_, &mask_}) {
      std::copy_n(s.data() + pos, v->size() * sizeof(float), reinterpret_cast<char*>(v->data()));
      pos += v->size() * sizeof(float);
    }
    return true;
  }

 private:
  template <class T>
  void set_last(const T* o) {
    const auto D = static_cast<std::size_t>(D_);
    for (std::size_t i = 0; i < D; ++i) obs_[obs_.size() - D + i] = static_cast<float>(o[i]);
  }

  int W_, D_, A_;
  std::vector<float> obs_, past_act_, mask_;
};

}  // namespace caerl::buffer
