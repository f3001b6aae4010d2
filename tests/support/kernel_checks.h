// Helpers of the hand-written kernels' tests (tests/nets/kernels/, tests/nets/cae_test.cpp):
// random inputs, the reference sigmoid in double, the largest difference from a reference, and a
// scope that forces a kernel's fallback build on.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace caerl::test {

// n floats uniform in [-scale, scale]
inline std::vector<float> randv(std::size_t n, std::mt19937& g, float scale = 2.0f) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (auto& x : v) x = u(g);
  return v;
}

inline double sig(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// max_i |a_i - b_i| in double, over a's size
template <class A, class B>
double max_diff(const A& a, const B& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(double(a[i]) - double(b[i])));
  return m;
}

// set(on) for the scope, set(false) at its end: a kernel's force_* switch (force_scalar_rnn_gates,
// force_baseline_lstm_gates, force_baseline_attention_kernels)
class ForcedPath {
 public:
  ForcedPath(void (*set)(bool), bool on) : set_(set) { set_(on); }
  ~ForcedPath() { set_(false); }
  ForcedPath(const ForcedPath&) = delete;
  ForcedPath& operator=(const ForcedPath&) = delete;

 private:
  void (*set_)(bool);
};

}  // namespace caerl::test
