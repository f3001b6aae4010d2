#include "buffer/replay_buffer.h"

#include <algorithm>
#include <cstring>
#include <istream>
#include <new>
#include <ostream>
#include <string>
#include <unistd.h>

#include "core/error.h"

namespace caerl::buffer {

EpisodeStart parse_episode_start(const std::string& name) {
  if (name == "zero_pad") return EpisodeStart::kZeroPad;
  if (name == "random_prefix") return EpisodeStart::kRandomPrefix;
  throw Error("unknown buffer.episode_start '" + name + "'; known: zero_pad, random_prefix");
}

namespace {
// what the flat storage takes: per slot an observation, an action, a reward, the flags byte and
// the step-in-episode counter (the same sum, before allocating and after)
double storage_bytes(std::int64_t slots, int obs_dim, int act_dim) {
  return static_cast<double>(slots) *
         (sizeof(float) * static_cast<double>(obs_dim + act_dim + 1) + sizeof(std::uint8_t) + sizeof(std::int32_t));
}
// the slots for `capacity` steps (one per step plus each episode's padding), checked before the
// arithmetic can overflow
std::int64_t slots_for(std::int64_t capacity) {
  CAERL_CHECK(capacity > 0 && capacity <= (std::int64_t{1} << 40), "buffer.capacity ", capacity,
              ": expected a step count in [1, 2^40]");
  return capacity + capacity / 64 + 2;
}
}  // namespace

ReplayBuffer::ReplayBuffer(int obs_dim, int act_dim, std::int64_t capacity)
    : obs_dim_(obs_dim), act_dim_(act_dim), capacity_(capacity), slots_(slots_for(capacity)) {
  CAERL_CHECK(obs_dim > 0 && act_dim > 0, "replay buffer: dimensions must be positive");
  // what it will take, before taking it: a capacity typo should be an error naming the key, not
  // std::bad_alloc (or the machine swapping)
  const double need = storage_bytes(slots_, obs_dim_, act_dim_);
  const double ram = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  CAERL_CHECK(ram <= 0 || need <= ram, "buffer.capacity ", capacity, ": the replay buffer would need ",
              need / (1 << 30), " GiB (", obs_dim_, " + ", act_dim_,
              " floats per step), more than this "
              "machine's ",
              ram / (1 << 30), " GiB of memory");
  const auto n = static_cast<std::size_t>(slots_);
  try {
    obs_.assign(n * static_cast<std::size_t>(obs_dim_), 0.0f);
    act_.assign(n * static_cast<std::size_t>(act_dim_), 0.0f);
    reward_.assign(n, 0.0f);
    flags_.assign(n, 0);
    t_in_ep_.assign(n, 0);
  } catch (const std::bad_alloc&) {
    throw Error("buffer.capacity " + std::to_string(capacity) + ": cannot allocate the replay buffer (" +
                std::to_string(need / (1 << 30)) + " GiB)");
  }
}

std::size_t ReplayBuffer::bytes() const { return static_cast<std::size_t>(storage_bytes(slots_, obs_dim_, act_dim_)); }

std::int64_t ReplayBuffer::size() const { return stored_; }

void ReplayBuffer::write_obs(std::int64_t g, const float* obs, std::int32_t t_in_episode) {
  const std::size_t s = slot(g);
  if (flags_[s] & kHasStep) --stored_;  // overwriting the oldest step of the ring
  std::memcpy(&obs_[s * static_cast<std::size_t>(obs_dim_)], obs, sizeof(float) * static_cast<std::size_t>(obs_dim_));
  flags_[s] = 0;
  t_in_ep_[s] = t_in_episode;
}

void ReplayBuffer::start_episode(const float* obs0) {
  write_obs(head_, obs0, 0);
  ++head_;
  in_episode_ = true;
}

void ReplayBuffer::add_step(const float* action, float reward, bool terminated, bool truncated, const float* next_obs) {
  CAERL_CHECK(in_episode_, "replay buffer: add_step() without start_episode()");
  const std::int64_t g = head_ - 1;  // the slot holding the current observation
  const std::size_t s = slot(g);
  std::memcpy(&act_[s * static_cast<std::size_t>(act_dim_)], action,
              sizeof(float) * static_cast<std::size_t>(act_dim_));
  reward_[s] = reward;
  flags_[s] = static_cast<std::uint8_t>(kHasStep | (terminated ? kTerminated : 0) | (truncated ? kTruncated : 0));
  write_obs(head_, next_obs, t_in_ep_[s] + 1);
  ++head_;
  ++steps_;
  ++stored_;
  if (terminated || truncated) in_episode_ = false;
}

int ReplayBuffer::available_history(std::int64_t g, int history, EpisodeStart mode) const {
  const std::size_t s = slot(g);
  if (!(flags_[s] & kHasStep)) return -1;
  const std::int64_t behind = std::min<std::int64_t>(t_in_ep_[s], g - oldest());
  const int h = static_cast<int>(std::min<std::int64_t>(history, behind));
  if (mode == EpisodeStart::kRandomPrefix && h < history) return -1;
  return h;
}

void ReplayBuffer::sample(int batch, int history, EpisodeStart mode, Rng& rng, Batch& out) const {
  CAERL_CHECK(batch > 0 && history >= 0, "replay buffer: bad sample request");
  const std::int64_t lo = oldest();
  const std::int64_t n = head_ - 1 - lo;  // candidate slots [lo, head - 1)
  CAERL_CHECK(steps_ > 0 && n > 0, "replay buffer: sample() on an empty buffer");
  const int W = history + 1;
  out.resize(batch, W, obs_dim_, act_dim_);
  const auto od = static_cast<std::size_t>(obs_dim_), ad = static_cast<std::size_t>(act_dim_);
  const auto Wz = static_cast<std::size_t>(W);
  std::fill(out.obs.begin(), out.obs.end(), 0.0f);
  std::fill(out.next_obs.begin(), out.next_obs.end(), 0.0f);
  std::fill(out.act.begin(), out.act.end(), 0.0f);
  std::fill(out.mask.begin(), out.mask.end(), 0.0f);
  std::fill(out.next_mask.begin(), out.next_mask.end(), 0.0f);

  const long max_tries = 1000L * batch + 100000;
  long tries = 0;
  for (int b = 0; b < batch; ++b) {
    std::int64_t g;
    int h;
    do {
      CAERL_CHECK(++tries <= max_tries, "replay buffer: no sampleable window with history ", history, " (", size(),
                  " steps stored; with random_prefix, episodes must be longer than N)");
      g = lo + static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(n)));
      h = available_history(g, history, mode);
    } while (h < 0);

    const auto bz = static_cast<std::size_t>(b);
    const std::size_t s = slot(g);
    out.index[bz] = g;
    out.reward[bz] = reward_[s];
    out.done[bz] = (flags_[s] & kTerminated) ? 1.0f : 0.0f;
    // window position j holds step t - N + j; real for j >= N - h
    for (int j = history - h; j < W; ++j) {
      const std::size_t src = slot(g - (history - j));
      const auto jz = static_cast<std::size_t>(j);
      std::memcpy(&out.obs[(bz * Wz + jz) * od], &obs_[src * od], sizeof(float) * od);
      std::memcpy(&out.act[(bz * Wz + jz) * ad], &act_[src * ad], sizeof(float) * ad);
      out.mask[bz * Wz + jz] = 1.0f;
    }
    // the next window ends at g + 1 and has one more real step (up to W)
    const int hn = std::min(history, h + 1);
    for (int j = history - hn; j < W; ++j) {
      const std::size_t src = slot(g + 1 - (history - j));
      const auto jz = static_cast<std::size_t>(j);
      std::memcpy(&out.next_obs[(bz * Wz + jz) * od], &obs_[src * od], sizeof(float) * od);
      out.next_mask[bz * Wz + jz] = 1.0f;
    }
  }
}

TrainingBatch ReplayBuffer::sample_training(int batch, int history, int sequence_length, EpisodeStart mode, Rng& rng,
                                            TrainingSamples& out) const {
  if (sequence_length > 0) {
    sample_sequences(batch, sequence_length, rng, out.sequences);
    return out.sequences;
  }
  sample(batch, history, mode, rng, out.windows);
  return out.windows;
}

void ReplayBuffer::sample_sequences(int batch, int length, Rng& rng, SequenceBatch& out) const {
  CAERL_CHECK(batch > 0 && length > 0, "replay buffer: bad sequence request");
  const std::int64_t lo = oldest();
  const std::int64_t n = head_ - 1 - lo;
  CAERL_CHECK(steps_ > 0 && n > 0, "replay buffer: sample_sequences() on an empty buffer");
  const auto od = static_cast<std::size_t>(obs_dim_), ad = static_cast<std::size_t>(act_dim_);
  const auto B = static_cast<std::size_t>(batch), L = static_cast<std::size_t>(length);
  out.batch = batch;
  out.length = length;
  out.obs_dim = obs_dim_;
  out.act_dim = act_dim_;
  out.obs.assign(B * L * od, 0.0f);
  out.next_obs.assign(B * L * od, 0.0f);
  out.act.assign(B * L * ad, 0.0f);
  out.prev_act.assign(B * L * ad, 0.0f);
  out.reward.assign(B * L, 0.0f);
  out.prev_reward.assign(B * L, 0.0f);
  out.done.assign(B * L, 0.0f);
  out.mask.assign(B * L, 0.0f);

  // the episode being collected starts at `current`: its last slot holds its current observation
  const std::int64_t current = in_episode_ ? head_ - 1 - t_in_ep_[slot(head_ - 1)] : head_;
  // sample only finished episodes, once there is one (a finished episode leaves a step before it)
  const std::int64_t end = current - lo >= 2 ? current : head_ - 1;
  const std::int64_t span = static_cast<std::int64_t>(length) - 1;
  const auto valid_start = [&](std::int64_t g) {
    const std::size_t s = slot(g);
    if (!(flags_[s] & kHasStep)) return false;
    if (t_in_ep_[s] == 0) return true;  // an episode's first step: always (pomdp-baselines' index 0)
    // otherwise the whole window must lie inside the episode: its last step is a step of the same
    // episode (positions count up by one within an episode, the final observation has no step)
    const std::int64_t last = g + span;
    return last < head_ - 1 && (flags_[slot(last)] & kHasStep) && t_in_ep_[slot(last)] == t_in_ep_[s] + span;
  };
  long tries = 0;
  for (std::size_t b = 0; b < B; ++b) {
    std::int64_t g;
    do {
      CAERL_CHECK(++tries <= 1000L * batch + 100000, "replay buffer: no sampleable sequence start");
      g = lo + static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(end - lo)));
    } while (!valid_start(g));
    for (std::size_t k = 0; k < L; ++k) {
      const std::int64_t gk = g + static_cast<std::int64_t>(k);
      const std::size_t s = slot(gk);
      if (gk >= head_ - 1 || !(flags_[s] & kHasStep)) break;  // the episode ended
      const std::size_t row = b * L + k;
      std::memcpy(&out.obs[row * od], &obs_[s * od], sizeof(float) * od);
      std::memcpy(&out.next_obs[row * od], &obs_[slot(gk + 1) * od], sizeof(float) * od);
      std::memcpy(&out.act[row * ad], &act_[s * ad], sizeof(float) * ad);
      out.reward[row] = reward_[s];
      out.done[row] = (flags_[s] & kTerminated) ? 1.0f : 0.0f;
      out.mask[row] = 1.0f;
      if (k > 0) {  // the first step's previous action and reward stay zero
        const std::size_t p = slot(gk - 1);
        std::memcpy(&out.prev_act[row * ad], &act_[p * ad], sizeof(float) * ad);
        out.prev_reward[row] = reward_[p];
      }
    }
  }
}

namespace {

constexpr char kMagic[8] = {'C', 'A', 'E', 'R', 'L', 'B', 'U', 'F'};
constexpr std::uint32_t kVersion = 1;

template <class T>
void put(std::ostream& os, const T& v) {
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
T get(std::istream& is) {
  T v{};
  is.read(reinterpret_cast<char*>(&v), sizeof(T));
  CAERL_CHECK(is.good(), "replay buffer: checkpoint data is truncated");
  return v;
}

// writes/reads the ring range [lo, hi) of an array with `width` elements per slot
template <class T>
void put_range(std::ostream& os, const std::vector<T>& a, std::size_t width, std::int64_t lo, std::int64_t hi,
               std::int64_t slots) {
  for (std::int64_t g = lo; g < hi;) {
    const std::int64_t s = g % slots;
    const std::int64_t run = std::min(hi - g, slots - s);
    os.write(reinterpret_cast<const char*>(&a[static_cast<std::size_t>(s) * width]),
             static_cast<std::streamsize>(sizeof(T) * width * static_cast<std::size_t>(run)));
    g += run;
  }
}
template <class T>
void get_range(std::istream& is, std::vector<T>& a, std::size_t width, std::int64_t lo, std::int64_t hi,
               std::int64_t slots) {
  for (std::int64_t g = lo; g < hi;) {
    const std::int64_t s = g % slots;
    const std::int64_t run = std::min(hi - g, slots - s);
    is.read(reinterpret_cast<char*>(&a[static_cast<std::size_t>(s) * width]),
            static_cast<std::streamsize>(sizeof(T) * width * static_cast<std::size_t>(run)));
    CAERL_CHECK(is.good(), "replay buffer: checkpoint data is truncated");
    g += run;
  }
}

}  // namespace

void ReplayBuffer::save(std::ostream& os) const {
  os.write(kMagic, sizeof kMagic);
  put(os, kVersion);
  put(os, obs_dim_);
  put(os, act_dim_);
  put(os, capacity_);
  put(os, head_);
  put(os, steps_);
  put(os, stored_);
  put(os, static_cast<std::uint8_t>(in_episode_));
  const std::int64_t lo = oldest();
  put_range(os, obs_, static_cast<std::size_t>(obs_dim_), lo, head_, slots_);
  put_range(os, act_, static_cast<std::size_t>(act_dim_), lo, head_, slots_);
  put_range(os, reward_, 1, lo, head_, slots_);
  put_range(os, flags_, 1, lo, head_, slots_);
  put_range(os, t_in_ep_, 1, lo, head_, slots_);
}

void ReplayBuffer::load(std::istream& is) {
  char magic[8];
  is.read(magic, sizeof magic);
  CAERL_CHECK(is.good() && std::memcmp(magic, kMagic, sizeof kMagic) == 0,
              "replay buffer: not a caerl replay buffer (bad magic)");
  CAERL_CHECK(get<std::uint32_t>(is) == kVersion, "replay buffer: unsupported format version");
  const int od = get<int>(is), ad = get<int>(is);
  const auto cap = get<std::int64_t>(is);
  CAERL_CHECK(od == obs_dim_ && ad == act_dim_ && cap == capacity_, "replay buffer: checkpoint holds obs_dim ", od,
              ", act_dim ", ad, ", capacity ", cap, "; this run has ", obs_dim_, ", ", act_dim_, ", ", capacity_);
  head_ = get<std::int64_t>(is);
  steps_ = get<std::int64_t>(is);
  stored_ = get<std::int64_t>(is);
  in_episode_ = get<std::uint8_t>(is) != 0;
  CAERL_CHECK(head_ >= 0 && steps_ >= 0 && stored_ >= 0 && stored_ <= head_ && stored_ <= slots_ && steps_ <= head_,
              "replay buffer: inconsistent counters in the checkpoint (head ", head_, ", steps ", steps_, ", stored ",
              stored_, ", ", slots_, " slots)");
  const std::int64_t lo = oldest();
  get_range(is, obs_, static_cast<std::size_t>(obs_dim_), lo, head_, slots_);
  get_range(is, act_, static_cast<std::size_t>(act_dim_), lo, head_, slots_);
  get_range(is, reward_, 1, lo, head_, slots_);
  get_range(is, flags_, 1, lo, head_, slots_);
  get_range(is, t_in_ep_, 1, lo, head_, slots_);
}

}  // namespace caerl::buffer
