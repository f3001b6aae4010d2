// The median of timed rounds, as Python's statistics.median (the mean of the two middle values of
// an even count), so the C++ and Python sides of a benchmark summarise their rounds alike.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace caerl::bench {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

}  // namespace caerl::bench
