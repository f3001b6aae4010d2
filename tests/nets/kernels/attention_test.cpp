// The CAE attention kernels with the batch in the vector lanes against the row kernels, called
// directly: every output bit the same (forward output, attention weights, backward), for both the
// build the CPU picks and the x86-64 baseline build, with and without a key mask, at Hopper's
// token counts and at shapes with tails (a partial tile, L not a multiple of 8 or of the 4-row
// block, head sizes other than 8).
#include "nets/kernels/attention.h"

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "support/kernel_checks.h"

using namespace caerl::nets::kernels;

using caerl::test::randv;

namespace {

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST_CASE("the lane-major attention kernels give the row kernels' bits", "[unit][nets][kernels]") {
  struct Shape {
    std::int64_t B, L, C, H;
  };
  std::mt19937 gen(5);
  for (const bool baseline : {false, true}) {
    caerl::test::ForcedPath guard(force_baseline_attention_kernels, baseline);
    for (const Shape sh :
         {Shape{256, 20, 32, 4}, Shape{40, 12, 32, 4}, Shape{17, 20, 32, 4}, Shape{1, 20, 32, 4}, Shape{9, 9, 12, 4},
          Shape{16, 17, 32, 2}, Shape{5, 5, 48, 3}, Shape{3, 1, 32, 4}, Shape{20, 30, 16, 2}}) {
      for (const bool masked : {false, true}) {
        for (const float scale : {1.5f, 6.0f}) {  // 6: peaked softmaxes, weights near 0 and 1
          const auto [B, L, C, H] = sh;
          INFO((baseline ? "baseline build" : "the CPU's build")
               << ": B " << B << " L " << L << " C " << C << " H " << H << (masked ? " masked" : "") << " scale "
               << scale);
          const auto qkv = randv(static_cast<std::size_t>(B * L * 3 * C), gen, scale);
          const auto g = randv(static_cast<std::size_t>(B * L * C), gen);
          std::vector<float> mask;
          if (masked) {
            std::bernoulli_distribution pad(0.3);
            mask.assign(static_cast<std::size_t>(B * L), 0.0f);
            for (std::int64_t b = 0; b < B; ++b) {
              for (std::int64_t j = 0; j + 1 < L; ++j)
                mask[static_cast<std::size_t>(b * L + j)] = pad(gen) ? -1e9f : 0.0f;
            }
          }
          const float* m = masked ? mask.data() : nullptr;
          const auto tiles = (B + kLaneTile - 1) / kLaneTile;
          std::vector<float> o_rows(g.size()), o_lanes(g.size()), o_none(g.size());
          std::vector<float> p_rows(static_cast<std::size_t>(B * H * L * L));
          std::vector<float> p_lanes(static_cast<std::size_t>(tiles * H * L * L * kLaneTile));
          attention_forward(qkv.data(), m, o_rows.data(), p_rows.data(), B, L, C, H);
          attention_forward_lanes(qkv.data(), m, o_lanes.data(), p_lanes.data(), B, L, C, H);
          attention_forward_lanes(qkv.data(), m, o_none.data(), nullptr, B, L, C, H);
          CHECK(same_bits(o_rows, o_lanes));
          CHECK(same_bits(o_rows, o_none));
          std::vector<float> p_back(p_rows.size());  // lane-major -> [B, H, L, L]
          for (std::int64_t b = 0; b < B; ++b) {
            for (std::int64_t x = 0; x < H * L * L; ++x) {
              p_back[static_cast<std::size_t>(b * H * L * L + x)] =
                  p_lanes[static_cast<std::size_t>(((b / kLaneTile) * H * L * L + x) * kLaneTile + b % kLaneTile)];
            }
          }
          CHECK(same_bits(p_rows, p_back));
          std::vector<float> d_rows(qkv.size(), 1.0f), d_lanes(qkv.size(), 2.0f);  // every element written
          attention_backward(qkv.data(), p_rows.data(), g.data(), d_rows.data(), B, L, C, H);
          attention_backward_lanes(qkv.data(), p_lanes.data(), g.data(), d_lanes.data(), B, L, C, H);
          CHECK(same_bits(d_rows, d_lanes));
        }
      }
    }
  }
}
