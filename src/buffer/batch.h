// A sampled minibatch of windowed transitions (s̄_t, ā_t, r_t, s̄_{t+1}), torch-free, as flat
// row-major float arrays that an algorithm wraps with torch::from_blob (no copy).
// W = N + 1 window positions, oldest first; the current step is position W - 1.
#pragma once

#include <cstdint>
#include <vector>

namespace caerl::buffer {

struct Batch {
  int batch = 0;   // B
  int window = 0;  // W = N + 1
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<float> obs;           // [B, W, obs_dim]  o_{t-N..t}; zeros where mask is 0
  std::vector<float> act;           // [B, W, act_dim]  a_{t-N..t}; a_t is the action taken
  std::vector<float> mask;          // [B, W]           1 where the window position is real
  std::vector<float> reward;        // [B]              r_t
  std::vector<float> done;          // [B]              1 if the step terminated (no bootstrap)
  std::vector<float> next_obs;      // [B, W, obs_dim]  o_{t-N+1..t+1}
  std::vector<float> next_mask;     // [B, W]
  std::vector<std::int64_t> index;  // [B] global step index of each sample (tests, debugging)

  void resize(int b, int w, int od, int ad) {
    batch = b;
    window = w;
    obs_dim = od;
    act_dim = ad;
    const auto B = static_cast<std::size_t>(b), W = static_cast<std::size_t>(w);
    obs.resize(B * W * static_cast<std::size_t>(od));
    next_obs.resize(obs.size());
    act.resize(B * W * static_cast<std::size_t>(ad));
    mask.resize(B * W);
    next_mask.resize(B * W);
    reward.resize(B);
    done.resize(B);
    index.resize(B);
  }
};

// B subsequences of L consecutive steps of one episode each (recurrent training, e.g. RMF):
// position k holds o_k, a_k, r_k, done_k, o_{k+1}, and the action/reward before it for RNN input
struct SequenceBatch {
  int batch = 0;   // B
  int length = 0;  // L
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<float> obs;          // [B, L, obs_dim]
  std::vector<float> next_obs;     // [B, L, obs_dim]
  std::vector<float> act;          // [B, L, act_dim]
  std::vector<float> prev_act;     // [B, L, act_dim]  a_{k-1}, zeros at the subsequence's first step
  std::vector<float> reward;       // [B, L]
  std::vector<float> prev_reward;  // [B, L]
  std::vector<float> done;         // [B, L]
  std::vector<float> mask;         // [B, L]  1 for real steps, 0 past the episode's end
};

// what one update trains on: windows (every algorithm but the recurrent ones) or subsequences
// (algos::Algorithm::sequence_length() > 0); a view, made implicitly from either batch
struct TrainingBatch {
  const Batch* windows = nullptr;
  const SequenceBatch* sequences = nullptr;
  TrainingBatch(const Batch& b) : windows(&b) {}            // NOLINT(google-explicit-constructor)
  TrainingBatch(const SequenceBatch& s) : sequences(&s) {}  // NOLINT(google-explicit-constructor)
};

// the storage an update's batch is sampled into (ReplayBuffer::sample_training), reused step to step
struct TrainingSamples {
  Batch windows;
  SequenceBatch sequences;
};

}  // namespace caerl::buffer
