// The replay buffer: window edges at episode starts (both modes), termination vs truncation,
// wrap-around, sequences, save/load, memory.
#include "buffer/replay_buffer.h"

#include <catch2/catch.hpp>
#include <map>
#include <sstream>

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

TEST_CASE("the final observation of an episode is stored once and never sampled as a step",
          "[unit][buffer]") {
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

TEST_CASE("wrap-around: the oldest steps are overwritten and windows stop at the oldest slot",
          "[unit][buffer]") {
  ReplayBuffer b(1, 1, 64);  // 64 + 1 + 2 = 67 slots
  REQUIRE(b.slots() == 67);
  add_episode(b, 1, 50, true);  // 51 slots
  add_episode(b, 2, 50, true);  // wraps: overwrites most of episode 1
  CHECK(b.size() <= 67);
  CHECK(b.steps_added() == 100);
  Rng rng(4);
  buffer::Batch batch;
  const int N = 5, W = 6;
  for (int rep = 0; rep < 30; ++rep) {
    b.sample(64, N, EpisodeStart::kZeroPad, rng, batch);
    for (int i = 0; i < 64; ++i) {
      const int g = static_cast<int>(batch.index[static_cast<std::size_t>(i)]);
      CHECK(g >= b.head() - b.slots());
      const float cur = at(batch.obs, i, N, W);
      const int ep = static_cast<int>(cur) / 100, t = static_cast<int>(cur) % 100;
      for (int j = 0; j < W; ++j) {
        if (at(batch.mask, i, j, W) == 1.0f) {
          // real entries are consecutive steps of the same episode, inside the ring
          CHECK(at(batch.obs, i, j, W) == static_cast<float>(100 * ep + t - (N - j)));
          CHECK(g - (N - j) >= b.head() - b.slots());
        }
      }
    }
  }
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

TEST_CASE("save/load round-trips the ring and refuses truncated or mismatched data", "[unit][buffer]") {
  ReplayBuffer a(1, 1, 64);
  add_episode(a, 1, 50, true);
  add_episode(a, 2, 30, false);
  std::stringstream ss;
  a.save(ss);
  const std::string bytes = ss.str();
  ReplayBuffer b(1, 1, 64);
  std::istringstream in(bytes);
  b.load(in);
  Rng r1(9), r2(9);
  buffer::Batch x, y;
  a.sample(32, 3, EpisodeStart::kZeroPad, r1, x);
  b.sample(32, 3, EpisodeStart::kZeroPad, r2, y);
  CHECK(x.obs == y.obs);
  CHECK(x.act == y.act);
  CHECK(x.next_obs == y.next_obs);
  CHECK(x.done == y.done);
  ReplayBuffer c(1, 1, 64);
  std::istringstream trunc(bytes.substr(0, bytes.size() / 2));
  CHECK_THROWS_WITH(c.load(trunc), Catch::Contains("truncated"));
  ReplayBuffer d(2, 1, 64);
  std::istringstream other(bytes);
  CHECK_THROWS_WITH(d.load(other), Catch::Contains("obs_dim 1"));
}

TEST_CASE("1,000,000 Ant-v4 steps fit in 200 MB", "[unit][buffer]") {
  ReplayBuffer b(27, 8, 1'000'000);
  CHECK(b.bytes() <= 200u * 1000u * 1000u);
}

TEST_CASE("the acting window matches the sampled window", "[unit][buffer]") {
  ReplayBuffer b(1, 1, 100);
  buffer::HistoryWindow h(2, 1, 1);
  float o = 100;
  b.start_episode(&o);
  h.reset(&o);
  for (int t = 0; t < 3; ++t) {
    const float a = static_cast<float>(100 + t) + 0.5f, next = static_cast<float>(100 + t + 1);
    b.add_step(&a, 0, false, false, &next);
    h.push(&a, &next);
  }
  // window at t = 3: o_1, o_2, o_3; past actions a_1, a_2
  CHECK(std::vector<float>(h.obs(), h.obs() + 3) == std::vector<float>{101, 102, 103});
  CHECK(std::vector<float>(h.past_act(), h.past_act() + 2) == std::vector<float>{101.5f, 102.5f});
  CHECK(std::vector<float>(h.mask(), h.mask() + 3) == std::vector<float>{1, 1, 1});
  buffer::HistoryWindow fresh(2, 1, 1);
  fresh.reset(&o);
  CHECK(std::vector<float>(fresh.mask(), fresh.mask() + 3) == std::vector<float>{0, 0, 1});
}

TEST_CASE("a capacity beyond the machine's memory is an error naming buffer.capacity", "[unit][buffer]") {
  CHECK_THROWS_WITH(ReplayBuffer(27, 8, 1'000'000'000'000),
                    Catch::Contains("buffer.capacity 1000000000000: the replay buffer would need") &&
                        Catch::Contains("GiB of memory"));
}
