// The replay buffer: window edges at episode starts (both modes), termination vs truncation,
// wrap-around, sequences, save/load, memory.
#include "buffer/replay_buffer.h"

#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "buffer/history.h"

using namespace caerl;
using buffer::EpisodeStart;
using buffer::ReplayBuffer;

namespace {
// observation value encodes (episode, t): 100 * episode + t; action = that value + 0.5
void add_episode(ReplayBuffer& b, int episode, int steps, bool terminate_at_end) {
  float o = static_cast<float>(100 * episode);
  b.start_episode(&o);
  for (int t = 0; t < steps; ++t) {
    const float a = static_cast<float>(100 * episode + t) + 0.5f;
    const float next = static_cast<float>(100 * episode + t + 1);
    const bool last = t == steps - 1;
    b.add_step(&a, static_cast<float>(t), last && terminate_at_end, last && !terminate_at_end, &next);
  }
}

float at(const std::vector<float>& v, int b, int j, int W) { return v[static_cast<std::size_t>(b * W + j)]; }
template <class T>
T el(const std::vector<T>& v, int i) {
  return v[static_cast<std::size_t>(i)];
}
}  // namespace

TEST_CASE("windows never cross episode starts: zero_pad pads with zeros and mask 0", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 1000);
  add_episode(b, 1, 10, true);
  add_episode(b, 2, 10, false);
  CHECK(b.size() == 20);
  Rng rng(1);
  buffer::Batch batch;
  const int N = 3, W = N + 1;
  bool saw_start = false, saw_second = false;
  for (int rep = 0; rep < 50; ++rep) {
    b.sample(64, N, EpisodeStart::kZeroPad, rng, batch);
    for (int i = 0; i < 64; ++i) {
      const float cur = at(batch.obs, i, N, W);
      const int ep = static_cast<int>(cur) / 100, t = static_cast<int>(cur) % 100;
      REQUIRE(at(batch.mask, i, N, W) == 1.0f);
      for (int j = 0; j < W; ++j) {
        const int step = t - (N - j);
        if (step < 0) {
          CHECK(at(batch.mask, i, j, W) == 0.0f);
          CHECK(at(batch.obs, i, j, W) == 0.0f);
          CHECK(at(batch.act, i, j, W) == 0.0f);
        } else {
          CHECK(at(batch.mask, i, j, W) == 1.0f);
          CHECK(at(batch.obs, i, j, W) == static_cast<float>(100 * ep + step));
          CHECK(at(batch.act, i, j, W) == static_cast<float>(100 * ep + step) + 0.5f);
        }
        // the next window is shifted by one step
        const int nstep = step + 1;
        CHECK(at(batch.next_mask, i, j, W) == (nstep >= 0 ? 1.0f : 0.0f));
        if (nstep >= 0) CHECK(at(batch.next_obs, i, j, W) == static_cast<float>(100 * ep + nstep));
      }
      CHECK(batch.reward[static_cast<std::size_t>(i)] == static_cast<float>(t));
      // episode 1 terminated at its last step; episode 2 was truncated: bootstrap
      CHECK(batch.done[static_cast<std::size_t>(i)] == ((ep == 1 && t == 9) ? 1.0f : 0.0f));
      saw_start = saw_start || t == 0;
      saw_second = saw_second || ep == 2;
    }
  }
  CHECK(saw_start);
  CHECK(saw_second);
}

TEST_CASE("random_prefix samples only steps with a full history", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 1000);
  add_episode(b, 1, 6, true);
  add_episode(b, 2, 3, true);  // shorter than N + 1: never sampled with N = 3
  Rng rng(2);
  buffer::Batch batch;
  const int N = 3, W = 4;
  for (int rep = 0; rep < 20; ++rep) {
    b.sample(32, N, EpisodeStart::kRandomPrefix, rng, batch);
    for (int i = 0; i < 32; ++i) {
      const float cur = at(batch.obs, i, N, W);
      CHECK(static_cast<int>(cur) / 100 == 1);
      CHECK(static_cast<int>(cur) % 100 >= N);
      for (int j = 0; j < W; ++j) CHECK(at(batch.mask, i, j, W) == 1.0f);
    }
  }
  ReplayBuffer short_only(1, 1, 100);
  add_episode(short_only, 1, 2, true);
  CHECK_THROWS_WITH(short_only.sample(4, 3, EpisodeStart::kRandomPrefix, rng, batch),
                    Catch::Contains("no sampleable window with history 3"));
}

TEST_CASE("the final observation of an episode is stored once and never sampled as a step", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 100);
  add_episode(b, 1, 1, true);
  add_episode(b, 2, 1, false);
  Rng rng(3);
  buffer::Batch batch;
  b.sample(200, 0, EpisodeStart::kZeroPad, rng, batch);
  int ones = 0;
  for (int i = 0; i < 200; ++i) {
    const float o = batch.obs[static_cast<std::size_t>(i)];
    CHECK((o == 100.0f || o == 200.0f));  // only the two real steps
    CHECK(batch.next_obs[static_cast<std::size_t>(i)] == o + 1.0f);
    ones += o == 100.0f;
  }
  CHECK(ones > 60);
  CHECK(ones < 140);  // uniform over the two
}

TEST_CASE("wrap-around: the oldest steps are overwritten and windows stop at the oldest slot", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 64);  // 64 + 1 + 2 = 67 slots
  REQUIRE(b.slots() == 67);
  add_episode(b, 1, 50, true);  // global slots 0..50
  add_episode(b, 2, 50, true);  // 51..101: the ring now holds slots 35..101
  CHECK(b.head() == 102);
  const std::int64_t oldest = b.head() - b.slots();
  REQUIRE(oldest == 35);
  // episode 1's steps 35..49 (slot 50 is its final observation) and all 50 of episode 2
  CHECK(b.size() == 15 + 50);
  CHECK(b.steps_added() == 100);
  Rng rng(4);
  buffer::Batch batch;
  const int N = 5, W = 6;
  std::map<float, int> seen;  // current observation -> draws
  for (int rep = 0; rep < 30; ++rep) {
    b.sample(64, N, EpisodeStart::kZeroPad, rng, batch);
    for (int i = 0; i < 64; ++i) {
      const std::int64_t g = batch.index[static_cast<std::size_t>(i)];
      CHECK(g >= oldest);
      const float cur = at(batch.obs, i, N, W);
      ++seen[cur];
      const int ep = static_cast<int>(cur) / 100, t = static_cast<int>(cur) % 100;
      CHECK(g == (ep == 1 ? t : 51 + t));
      for (int j = 0; j < W; ++j) {
        // a position is real exactly when its step is in this episode and its slot in the ring
        const bool real = t - (N - j) >= 0 && g - (N - j) >= oldest;
        CAPTURE(ep, t, j);
        CHECK(at(batch.mask, i, j, W) == (real ? 1.0f : 0.0f));
        CHECK(at(batch.obs, i, j, W) == (real ? static_cast<float>(100 * ep + t - (N - j)) : 0.0f));
        const bool next_real = t - (N - j) + 1 >= 0 && g - (N - j) + 1 >= oldest;
        CHECK(at(batch.next_mask, i, j, W) == (next_real ? 1.0f : 0.0f));
      }
    }
  }
  // every stored step is sampled, and only those
  CHECK(seen.size() == 65);
  CHECK(seen.begin()->first == 135.0f);
  CHECK(seen.rbegin()->first == 249.0f);
}

TEST_CASE("subsequences stay inside one episode and mask the rest", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 1000);
  add_episode(b, 1, 5, true);    // shorter than the subsequences: sampled from its first step only
  add_episode(b, 2, 30, false);  // valid starts 0..22 (30 - 8 + 1 of them)
  Rng rng(5);
  buffer::SequenceBatch s;
  b.sample_sequences(50, 8, rng, s);
  for (int i = 0; i < 50; ++i) {
    const float first = s.obs[static_cast<std::size_t>(i * 8)];
    const int ep = static_cast<int>(first) / 100, t0 = static_cast<int>(first) % 100;
    CHECK(t0 <= (ep == 1 ? 0 : 22));
    for (int k = 0; k < 8; ++k) {
      const auto row = static_cast<std::size_t>(i * 8 + k);
      const bool real = (ep == 1 ? t0 + k < 5 : t0 + k < 30);
      CHECK(s.mask[row] == (real ? 1.0f : 0.0f));
      if (real) {
        CHECK(s.obs[row] == static_cast<float>(100 * ep + t0 + k));
        CHECK(s.next_obs[row] == static_cast<float>(100 * ep + t0 + k + 1));
        // zero previous action and reward at the subsequence's first step, as pomdp-baselines does
        CHECK(s.prev_act[row] == (k == 0 ? 0.0f : static_cast<float>(100 * ep + t0 + k - 1) + 0.5f));
        CHECK(s.prev_reward[row] == (k == 0 ? 0.0f : static_cast<float>(t0 + k - 1)));
        CHECK(s.done[row] == ((ep == 1 && t0 + k == 4) ? 1.0f : 0.0f));
      }
    }
  }
}

TEST_CASE("subsequence starts are uniform over pomdp-baselines' valid starts of finished episodes", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 1000);
  add_episode(b, 1, 5, true);
  add_episode(b, 2, 30, false);
  // an episode in progress: never sampled while a finished one exists
  float o = 300.0f;
  b.start_episode(&o);
  for (int t = 0; t < 20; ++t) {
    const float a = 0.5f, next = static_cast<float>(301 + t);
    b.add_step(&a, 0.0f, false, false, &next);
  }
  Rng rng(9);
  buffer::SequenceBatch s;
  std::map<int, int> starts;  // 100 * episode + t0 -> count
  const int batches = 600, B = 40;
  for (int r = 0; r < batches; ++r) {
    b.sample_sequences(B, 8, rng, s);
    for (int i = 0; i < B; ++i) ++starts[static_cast<int>(s.obs[static_cast<std::size_t>(i * 8)])];
  }
  // exactly the 1 + 23 valid starts, each drawn ~1/24 of the time (1,000 of 24,000)
  REQUIRE(starts.size() == 24);
  CHECK(starts.begin()->first == 100);
  CHECK(starts.rbegin()->first == 222);
  for (const auto& [start, count] : starts) {
    INFO("start " << start);
    CHECK(count > 850);
    CHECK(count < 1150);
  }
  // with no finished episode yet, the one in progress is sampled (from its first 20 - 8 + 1 steps)
  ReplayBuffer c(1, 1, 1000);
  o = 100.0f;
  c.start_episode(&o);
  for (int t = 0; t < 20; ++t) {
    const float a = 0.5f, next = static_cast<float>(101 + t);
    c.add_step(&a, 0.0f, false, false, &next);
  }
  c.sample_sequences(64, 8, rng, s);
  for (int i = 0; i < 64; ++i) CHECK(s.obs[static_cast<std::size_t>(i * 8)] <= 112.0f);
}

namespace {
// obs component d of o_t in episode e: 1000 d + 100 e + t; action component j of a_t:
// -(1000 j + 100 e + t) - 0.5; r_t = 100 e + t + 0.25 (all exact in float)
float obs_value(int e, int t, int d) { return static_cast<float>(1000 * d + 100 * e + t); }
float act_value(int e, int t, int j) { return -static_cast<float>(1000 * j + 100 * e + t) - 0.5f; }
void add_steps(ReplayBuffer& b, int episode, int from, int to, bool end_terminates, bool ends) {
  std::vector<float> o(static_cast<std::size_t>(b.obs_dim())), a(static_cast<std::size_t>(b.act_dim()));
  const auto fill_obs = [&](int t) {
    for (int d = 0; d < b.obs_dim(); ++d) o[static_cast<std::size_t>(d)] = obs_value(episode, t, d);
  };
  if (from == 0) {
    fill_obs(0);
    b.start_episode(o.data());
  }
  for (int t = from; t < to; ++t) {
    for (int j = 0; j < b.act_dim(); ++j) a[static_cast<std::size_t>(j)] = act_value(episode, t, j);
    fill_obs(t + 1);
    const bool last = ends && t == to - 1;
    b.add_step(a.data(), static_cast<float>(100 * episode + t) + 0.25f, last && end_terminates, last && !end_terminates,
               o.data());
  }
}
// (episode, t) of the step whose o_t is `v` (component 0)
std::pair<int, int> step_of(float v) { return {static_cast<int>(v) / 100, static_cast<int>(v) % 100}; }
}  // namespace

TEST_CASE("several observation and action components keep their places in windows and subsequences", "[unit][buffer]") {
  const int D = 3, A = 2;
  ReplayBuffer b(D, A, 1000);
  add_steps(b, 1, 0, 12, true, true);
  add_steps(b, 2, 0, 7, false, true);
  Rng rng(6);
  buffer::Batch batch;
  const int N = 2, W = N + 1;
  for (int rep = 0; rep < 10; ++rep) {
    b.sample(32, N, EpisodeStart::kZeroPad, rng, batch);
    for (int i = 0; i < 32; ++i) {
      const auto [ep, t] = step_of(el(batch.obs, (i * W + N) * D));
      CAPTURE(ep, t);
      for (int j = 0; j < W; ++j) {
        const int pos = i * W + j, step = t - (N - j);
        for (int d = 0; d < D; ++d) {
          CHECK(el(batch.obs, pos * D + d) == (step >= 0 ? obs_value(ep, step, d) : 0.0f));
          CHECK(el(batch.next_obs, pos * D + d) == (step + 1 >= 0 ? obs_value(ep, step + 1, d) : 0.0f));
        }
        for (int k = 0; k < A; ++k) CHECK(el(batch.act, pos * A + k) == (step >= 0 ? act_value(ep, step, k) : 0.0f));
      }
      CHECK(el(batch.reward, i) == static_cast<float>(100 * ep + t) + 0.25f);
      CHECK(el(batch.done, i) == (ep == 1 && t == 11 ? 1.0f : 0.0f));
      CHECK(el(batch.index, i) == (ep == 1 ? t : 13 + t));
    }
  }
  buffer::SequenceBatch s;
  const int L = 5;
  b.sample_sequences(16, L, rng, s);
  for (int i = 0; i < 16; ++i) {
    const auto [ep, t0] = step_of(el(s.obs, i * L * D));
    const int T = ep == 1 ? 12 : 7;
    for (int k = 0; k < L && t0 + k < T; ++k) {
      const int row = i * L + k;
      for (int d = 0; d < D; ++d) {
        CHECK(el(s.obs, row * D + d) == obs_value(ep, t0 + k, d));
        CHECK(el(s.next_obs, row * D + d) == obs_value(ep, t0 + k + 1, d));
      }
      for (int j = 0; j < A; ++j) {
        CHECK(el(s.act, row * A + j) == act_value(ep, t0 + k, j));
        CHECK(el(s.prev_act, row * A + j) == (k == 0 ? 0.0f : act_value(ep, t0 + k - 1, j)));
      }
      CHECK(el(s.reward, row) == static_cast<float>(100 * ep + t0 + k) + 0.25f);
    }
  }
}

namespace {
void check_same(const buffer::Batch& x, const buffer::Batch& y) {
  CHECK(x.obs == y.obs);
  CHECK(x.act == y.act);
  CHECK(x.mask == y.mask);
  CHECK(x.reward == y.reward);
  CHECK(x.done == y.done);
  CHECK(x.next_obs == y.next_obs);
  CHECK(x.next_mask == y.next_mask);
  CHECK(x.index == y.index);
}
void check_same(const buffer::SequenceBatch& x, const buffer::SequenceBatch& y) {
  CHECK(x.obs == y.obs);
  CHECK(x.next_obs == y.next_obs);
  CHECK(x.act == y.act);
  CHECK(x.prev_act == y.prev_act);
  CHECK(x.reward == y.reward);
  CHECK(x.prev_reward == y.prev_reward);
  CHECK(x.done == y.done);
  CHECK(x.mask == y.mask);
}
}  // namespace

TEST_CASE("save/load round-trips the ring and refuses truncated or mismatched data", "[unit][buffer]") {
  // a wrapped ring (64 steps of capacity, 115 added) of 3-dim observations and 2-dim actions,
  // saved in the middle of an episode
  ReplayBuffer a(3, 2, 64);
  add_steps(a, 1, 0, 50, true, true);
  add_steps(a, 2, 0, 30, false, true);
  add_steps(a, 3, 0, 35, false, false);
  std::stringstream ss;
  a.save(ss);
  const std::string bytes = ss.str();
  ReplayBuffer b(3, 2, 64);
  std::istringstream in(bytes);
  b.load(in);
  CHECK(b.size() == a.size());
  CHECK(b.head() == a.head());
  CHECK(b.steps_added() == a.steps_added());
  const auto same_samples = [&] {
    Rng r1(9), r2(9);
    buffer::Batch x, y;
    for (const auto mode : {EpisodeStart::kZeroPad, EpisodeStart::kRandomPrefix}) {
      a.sample(32, 3, mode, r1, x);
      b.sample(32, 3, mode, r2, y);
      check_same(x, y);
    }
    buffer::SequenceBatch sx, sy;
    a.sample_sequences(16, 8, r1, sx);
    b.sample_sequences(16, 8, r2, sy);
    check_same(sx, sy);
  };
  same_samples();
  // both go on with the episode in progress, end it, and start another alike
  for (auto* buf : {&a, &b}) {
    add_steps(*buf, 3, 35, 40, true, true);
    add_steps(*buf, 4, 0, 3, false, false);
  }
  same_samples();

  ReplayBuffer c(3, 2, 64);
  std::istringstream trunc(bytes.substr(0, bytes.size() / 2));
  CHECK_THROWS_WITH(c.load(trunc), Catch::Contains("truncated"));
  ReplayBuffer d(2, 2, 64);
  std::istringstream other(bytes);
  CHECK_THROWS_WITH(d.load(other), Catch::Contains("obs_dim 3"));
}

TEST_CASE("1,000,000 Ant-v4 steps fit in 200 MB", "[unit][buffer]") {
  ReplayBuffer b(27, 8, 1'000'000);
  CHECK(b.bytes() <= 200u * 1000u * 1000u);
}

TEST_CASE("the acting window matches the sampled window at every step, across episode resets", "[unit][buffer]") {
  // what the policy sees when it acts at step t is the row the buffer samples for step t: the
  // observation window, its mask, and the past actions (the action window without a_t)
  const int D = 3, A = 2, N = 3, W = N + 1;
  ReplayBuffer b(D, A, 1000);
  buffer::HistoryWindow h(N, D, A);
  std::map<std::pair<int, int>, std::vector<float>> acting;  // (episode, t) -> obs | mask | past act
  for (int ep = 1; ep <= 2; ++ep) {
    std::vector<float> o(D), a(A);
    for (int d = 0; d < D; ++d) o[static_cast<std::size_t>(d)] = obs_value(ep, 0, d);
    b.start_episode(o.data());
    h.reset(o.data());  // the second episode's window holds nothing of the first
    for (int t = 0; t < 6; ++t) {
      auto& seen = acting[{ep, t}];
      seen.assign(h.obs(), h.obs() + W * D);
      seen.insert(seen.end(), h.mask(), h.mask() + W);
      seen.insert(seen.end(), h.past_act(), h.past_act() + N * A);
      for (int j = 0; j < A; ++j) a[static_cast<std::size_t>(j)] = act_value(ep, t, j);
      for (int d = 0; d < D; ++d) o[static_cast<std::size_t>(d)] = obs_value(ep, t + 1, d);
      b.add_step(a.data(), 0.0f, false, t == 5, o.data());
      h.push(a.data(), o.data());
    }
  }
  Rng rng(8);
  buffer::Batch batch;
  std::set<std::pair<int, int>> matched;
  const auto slice = [](const std::vector<float>& v, int from, int to) {
    return std::vector<float>(v.begin() + from, v.begin() + to);
  };
  for (int rep = 0; rep < 20; ++rep) {
    b.sample(16, N, EpisodeStart::kZeroPad, rng, batch);
    for (int i = 0; i < 16; ++i) {
      const auto key = step_of(el(batch.obs, (i * W + N) * D));
      CAPTURE(key.first, key.second);
      auto sampled = slice(batch.obs, i * W * D, (i + 1) * W * D);
      const auto m = slice(batch.mask, i * W, (i + 1) * W), past = slice(batch.act, i * W * A, (i * W + N) * A);
      sampled.insert(sampled.end(), m.begin(), m.end());
      sampled.insert(sampled.end(), past.begin(), past.end());
      REQUIRE(acting.count(key) == 1);
      CHECK(sampled == acting[key]);
      matched.insert(key);
    }
  }
  CHECK(matched.size() == 12);
  // a fresh window: only the current observation is real
  buffer::HistoryWindow fresh(2, 1, 1);
  const float o = 100;
  fresh.reset(&o);
  CHECK(std::vector<float>(fresh.mask(), fresh.mask() + 3) == std::vector<float>{0, 0, 1});
}

TEST_CASE("a capacity beyond the machine's memory is an error naming buffer.capacity", "[unit][buffer]") {
  CHECK_THROWS_WITH(ReplayBuffer(27, 8, 1'000'000'000'000),
                    Catch::Contains("buffer.capacity 1000000000000: the replay buffer would need") &&
                        Catch::Contains("GiB of memory"));
}
