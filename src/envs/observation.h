// Observation models: what the agent sees of the full observation. Composable:
//   <base>[+<corruption>]...   base: full | position | velocity
//   corruptions (LSTM-TD3's POMDP variants), applied in the order written:
//     flicker:P   the whole observation is zeroed with probability P
//     noise:S     i.i.d. Gaussian sensor noise with standard deviation S on every entry
//     missing:P   each entry is zeroed independently with probability P
// e.g. "position", "full+noise:0.1", "position+flicker:0.2". Randomness comes from the Rng passed
// in, seeded from the run seed.
#pragma once

#include <string>
#include <vector>

#include "core/rng.h"
#include "envs/env.h"

namespace caerl::envs {

class ObsModel {
 public:
  enum class Base { kFull, kPosition, kVelocity };
  struct Corruption {
    enum class Kind { kFlicker, kNoise, kMissing } kind;
    double value;
  };

  // throws caerl::Error naming the spec and the bad part
  static ObsModel parse(const std::string& text, const EnvSpec& spec);
  static std::vector<std::string> base_names();  // {"full", "position", "velocity"}

  int dim() const { return static_cast<int>(indices_.size()); }
  const std::string& text() const { return text_; }
  Base base() const { return base_; }
  const std::vector<Corruption>& corruptions() const { return corruptions_; }
  const std::vector<int>& indices() const { return indices_; }  // into the full observation

  // out[dim()] from full[spec.obs_dim]
  void apply(const std::vector<double>& full, std::vector<double>& out, Rng& rng) const;

 private:
  std::string text_;
  Base base_ = Base::kFull;
  std::vector<int> indices_;
  std::vector<Corruption> corruptions_;
};

// the dimension of a base model for an env (for tables)
int obs_dim(const EnvSpec& spec, ObsModel::Base base);

}  // namespace caerl::envs
