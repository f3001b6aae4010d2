// The health and termination rules of ENV_SPEC section 2 as pure functions of the state, so that
// their bounds (strict or inclusive) are pinned by unit tests at the exact edges.
#pragma once

#include <cmath>

namespace caerl::envs::rules {

// Hopper-v4: qpos[2..] and the raw qvel strictly inside (-100, 100), z > 0.7, |pitch| < 0.2
inline bool hopper_healthy(const double* qpos, int nq, const double* qvel, int nv) {
  for (int i = 2; i < nq; ++i) {
    if (!(qpos[i] > -100.0 && qpos[i] < 100.0)) return false;
  }
  for (int i = 0; i < nv; ++i) {
    if (!(qvel[i] > -100.0 && qvel[i] < 100.0)) return false;
  }
  const double z = qpos[1];
  const double angle = qpos[2];
  return z > 0.7 && angle > -0.2 && angle < 0.2;
}

// Walker2d-v4: 0.8 < z < 2.0 and -1 < pitch < 1 (strict); no state-range check
inline bool walker2d_healthy(const double* qpos) {
  const double z = qpos[1];
  const double angle = qpos[2];
  return z > 0.8 && z < 2.0 && angle > -1.0 && angle < 1.0;
}

// Ant-v4: qpos and qvel finite, 0.2 <= qpos[2] <= 1.0 (inclusive)
inline bool ant_healthy(const double* qpos, int nq, const double* qvel, int nv) {
  for (int i = 0; i < nq; ++i) {
    if (!std::isfinite(qpos[i])) return false;
  }
  for (int i = 0; i < nv; ++i) {
    if (!std::isfinite(qvel[i])) return false;
  }
  return 0.2 <= qpos[2] && qpos[2] <= 1.0;
}

// InvertedPendulum-v4: any observation entry non-finite, or |pole angle| > 0.2 (strict)
inline bool inverted_pendulum_terminated(const double* obs4) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(obs4[i])) return true;
  }
  return std::abs(obs4[1]) > 0.2;
}

}  // namespace caerl::envs::rules
