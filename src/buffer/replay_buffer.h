// The replay buffer: each environment step is stored once, in preallocated flat storage (a ring of
// slots); windows of any history length are built at sample time.
//
// Layout: an episode of T steps occupies T + 1 consecutive slots: slot k holds o_k and, for
// k < T, the step taken from it (a_k, r_k, terminated_k, truncated_k); the last slot holds only
// the final observation o_T. So o_{k+1} is always the next slot, and nothing is stored twice.
// Every slot also records its position in the episode, which is how windows stop at episode
// starts (and at the oldest slot still in the ring).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "buffer/batch.h"
#include "core/rng.h"

namespace caerl::buffer {

enum class EpisodeStart {
  kZeroPad,       // every step is sampled; missing history is zeros with mask 0 (LSTM-TD3)
  kRandomPrefix,  // only steps with a full history are sampled (CAE-TD3 Algorithm 1: the first N
                  // steps of each episode are taken with random actions to fill the window)
};
EpisodeStart parse_episode_start(const std::string& name);

class ReplayBuffer {
 public:
  // capacity in steps; storage holds capacity + capacity / 64 + 2 slots so that `capacity` steps
  // fit with their final observations for episodes of 64 steps or more
  ReplayBuffer(int obs_dim, int act_dim, std::int64_t capacity);

  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  std::int64_t capacity() const { return capacity_; }
  std::int64_t slots() const { return slots_; }
  // steps (transitions) currently stored, and ever added
  std::int64_t size() const;
  std::int64_t steps_added() const { return steps_; }
  std::size_t bytes() const;  // storage allocated

  // begins an episode with its first observation
  void start_episode(const float* obs0);
  // the step from the current observation: a_t, r_t, flags, then o_{t+1}
  void add_step(const float* action, float reward, bool terminated, bool truncated, const float* next_obs);

  // uniform over the sampleable steps; N = history (window W = N + 1)
  void sample(int batch, int history, EpisodeStart mode, Rng& rng, Batch& out) const;
  // B subsequences of `length` steps, as pomdp-baselines' sequence buffers sample them: the start
  // is uniform over the valid starts of the finished episodes, i.e. the first
  // max(1, T - length + 1) steps of an episode of T steps (a window fits inside its episode; an
  // episode shorter than `length` is sampled from its first step and the positions past its end
  // are masked). The episode still being collected is not sampled, unless no episode has
  // finished yet. Each subsequence's first step gets a zero previous action and reward, as its
  // hidden state starts at zero.
  void sample_sequences(int batch, int length, Rng& rng, SequenceBatch& out) const;
  // what an algorithm trains on: subsequences of `sequence_length` steps when it is > 0
  // (sample_sequences), else windows of history + 1 steps (sample), into `out`; the view of it
  TrainingBatch sample_training(int batch, int history, int sequence_length, EpisodeStart mode, Rng& rng,
                                TrainingSamples& out) const;

  std::int64_t head() const { return head_; }

  void save(std::ostream& os) const;
  // throws caerl::Error when the stream is truncated or the shapes differ
  void load(std::istream& is);

 private:
  enum Flag : std::uint8_t { kHasStep = 1, kTerminated = 2, kTruncated = 4 };
  std::size_t slot(std::int64_t g) const { return static_cast<std::size_t>(g % slots_); }
  std::int64_t oldest() const { return head_ > slots_ ? head_ - slots_ : 0; }
  void write_obs(std::int64_t g, const float* obs, std::int32_t t_in_episode);
  // history available behind global slot g (0..N), or -1 when g cannot be sampled
  int available_history(std::int64_t g, int history, EpisodeStart mode) const;

  int obs_dim_, act_dim_;
  std::int64_t capacity_, slots_;
  std::vector<float> obs_;             // [slots, obs_dim]
  std::vector<float> act_;             // [slots, act_dim]
  std::vector<float> reward_;          // [slots]
  std::vector<std::uint8_t> flags_;    // [slots]
  std::vector<std::int32_t> t_in_ep_;  // [slots]
  std::int64_t head_ = 0;              // next global slot to write
  std::int64_t steps_ = 0;             // steps ever added
  std::int64_t stored_ = 0;            // steps in the ring now
  bool in_episode_ = false;
};

}  // namespace caerl::buffer
