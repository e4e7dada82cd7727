// Pooling: hand-derived reference cases, then the row-split variants against
// the references on random shapes for every core count and schedule.
#include "wren/kernels/pool.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "core_runner.h"
#include "random_requant.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels {
namespace {

using testing::chance;
using testing::uniform;

Pool2dParams pool(int in_h, int in_w, int c, int k, int stride) {
  Pool2dParams p;
  p.in_h = in_h, p.in_w = in_w, p.c = c;
  p.k_h = p.k_w = k;
  p.stride_h = p.stride_w = stride;
  p.out_h = (in_h - k) / stride + 1;
  p.out_w = (in_w - k) / stride + 1;
  return p;
}

TEST(MaxPoolRef, TwoByTwoStrideTwoPerChannel) {
  const Pool2dParams p = pool(2, 4, 2, 2, 2);
  // HWC: pixel (y, x) holds channels {a, b}.
  const std::vector<uint8_t> in{1, 9, 5, 0, 2, 2, 3, 3, 7, 1, 0, 8, 4, 4, 6, 250};
  std::vector<uint8_t> out(4);
  ASSERT_EQ(validate_pool2d(p), "");
  maxpool_ref(p, in.data(), out.data());
  EXPECT_EQ(out, (std::vector<uint8_t>{7, 9, 6, 250}));
}

TEST(MaxPoolRef, SignedValuesAndPaddingIgnored) {
  Pool2dParams p = pool(1, 2, 1, 2, 2);
  p.in_type = p.out_type = DType::i8;
  p.pad_left = 1, p.pad_top = 1;
  p.out_h = 1, p.out_w = 1;
  const std::vector<int8_t> in{-5, -3};
  int8_t out = 0;
  ASSERT_EQ(validate_pool2d(p), "");
  maxpool_ref(p, in.data(), &out);
  EXPECT_EQ(out, -5);  // the window holds padding and the pixel -5 only: padding is not a zero
}

TEST(AvgPoolRef, SumIsRequantized) {
  const Pool2dParams p = pool(2, 2, 1, 2, 2);
  const std::vector<uint8_t> in{10, 20, 30, 41};
  const Requant quarter = Requant::from_quantlab({1}, {0}, 2, 0, 255);  // floor(sum / 4)
  uint8_t out = 0;
  avgpool_ref(p, quarter.view(), in.data(), &out);
  EXPECT_EQ(out, 25);  // floor(101 / 4)
}

TEST(AvgPoolRef, PaddedWindowCountsAsFull) {
  Pool2dParams p = pool(1, 1, 1, 2, 1);
  p.pad_bottom = p.pad_right = 1;
  p.out_h = p.out_w = 1;
  const std::vector<uint8_t> in{100};
  const Requant quarter = Requant::from_quantlab({1}, {0}, 2, 0, 255);
  uint8_t out = 0;
  avgpool_ref(p, quarter.view(), in.data(), &out);
  EXPECT_EQ(out, 25);
}

struct PoolCase {
  Pool2dParams p;
  std::vector<uint8_t> in;
  Requant rq;
  std::string text;
  std::size_t out_elems() const { return static_cast<std::size_t>(p.out_h) * p.out_w * p.c; }
};

PoolCase random_pool(std::mt19937& rng, bool average) {
  PoolCase c;
  Pool2dParams& p = c.p;
  do {
    p.in_h = chance(rng, 0.1) ? 1 : uniform(rng, 1, 14);
    p.in_w = chance(rng, 0.1) ? 1 : uniform(rng, 1, 14);
    p.k_h = uniform(rng, 1, 3);
    p.k_w = chance(rng, 0.8) ? p.k_h : uniform(rng, 1, 3);
    p.stride_h = uniform(rng, 1, 3);
    p.stride_w = chance(rng, 0.8) ? p.stride_h : uniform(rng, 1, 3);
    p.pad_top = uniform(rng, 0, p.k_h - 1);
    p.pad_bottom = uniform(rng, 0, p.k_h - 1);
    p.pad_left = uniform(rng, 0, p.k_w - 1);
    p.pad_right = uniform(rng, 0, p.k_w - 1);
  } while (p.in_h + p.pad_top + p.pad_bottom < p.k_h || p.in_w + p.pad_left + p.pad_right < p.k_w);
  p.out_h = (p.in_h + p.pad_top + p.pad_bottom - p.k_h) / p.stride_h + 1;
  p.out_w = (p.in_w + p.pad_left + p.pad_right - p.k_w) / p.stride_w + 1;
  // Also > one 64-channel block, and the 32/16-byte vectors with and without tails.
  p.c = chance(rng, 0.1)    ? uniform(rng, 60, 140)
        : chance(rng, 0.15) ? uniform(rng, 28, 52)
                            : uniform(rng, 1, 20);
  p.in_type = chance(rng, 0.5) ? DType::u8 : DType::i8;
  p.out_type = average ? (chance(rng, 0.5) ? DType::u8 : DType::i8) : p.in_type;
  c.in = testing::random_bytes(rng, static_cast<std::size_t>(p.in_h) * p.in_w * p.c);
  c.rq = testing::random_requant(rng, p.c, p.out_type);
  c.text = "in " + std::to_string(p.in_h) + "x" + std::to_string(p.in_w) + "x" +
           std::to_string(p.c) + " k " + std::to_string(p.k_h) + "x" + std::to_string(p.k_w) +
           " s " + std::to_string(p.stride_h) + "," + std::to_string(p.stride_w) + " pad " +
           std::to_string(p.pad_top) + std::to_string(p.pad_left) + std::to_string(p.pad_bottom) +
           std::to_string(p.pad_right) + " " + dtype_name(p.in_type) + "->" +
           dtype_name(p.out_type);
  if (average) c.text.append(" ").append(testing::describe(c.rq));
  return c;
}

void check_pool_variant(bool average, unsigned seed) {
  std::mt19937 rng(seed);
  for (int i = 0; i < 250; ++i) {
    const PoolCase c = random_pool(rng, average);
    ASSERT_EQ(average ? validate_pool2d(c.p) : validate_maxpool(c.p), "") << c.text;
    std::vector<uint8_t> expected(c.out_elems());
    if (average) {
      avgpool_ref(c.p, c.rq.view(), c.in.data(), expected.data());
    } else {
      maxpool_ref(c.p, c.in.data(), expected.data());
    }
    for (Isa isa : testing::supported_isas()) {
      for (int cores = 1; cores <= 8; ++cores) {
        for (auto host : testing::kAllHostThreads) {
          std::vector<uint8_t> out(c.out_elems(), 0x5A);
          testing::run_cores(
              host, cores, 0,
              [&](const KernelCtx& ctx) {
                if (average) {
                  avgpool_ho(ctx, c.p, c.rq.view(), c.in.data(), out.data());
                } else {
                  maxpool_ho(ctx, c.p, c.in.data(), out.data());
                }
              },
              isa);
          for (std::size_t e = 0; e < out.size(); ++e) {
            ASSERT_EQ(out[e], expected[e])
                << "seed " << seed << " case " << i << " element " << e << " cores " << cores << " "
                << testing::host_threads_name(host) << " " << isa_name(isa) << ": " << c.text;
          }
        }
      }
    }
    // A lone core writes exactly its rows.
    const int cores = uniform(rng, 2, 8), core = uniform(rng, 0, cores - 1);
    std::vector<uint8_t> out(c.out_elems(), 0x5A);
    if (average) {
      avgpool_ho(KernelCtx{core, cores, {}}, c.p, c.rq.view(), c.in.data(), out.data());
    } else {
      maxpool_ho(KernelCtx{core, cores, {}}, c.p, c.in.data(), out.data());
    }
    const Range rows = split_range(c.p.out_h, core, cores);
    for (std::size_t e = 0; e < out.size(); ++e) {
      const int row = static_cast<int>(e / (static_cast<std::size_t>(c.p.out_w) * c.p.c));
      const bool mine = row >= rows.begin && row < rows.end;
      ASSERT_EQ(out[e], mine ? expected[e] : 0x5A)
          << "core " << core << "/" << cores << (mine ? " own row " : " wrote foreign row ") << row
          << ": " << c.text;
    }
  }
}

TEST(MaxPoolHo, MatchesReference) {
  check_pool_variant(false, 7001);
}
TEST(MaxPoolHo, DronetShapeMatchesReferenceAtEveryIsa) {
  // 100x100x32 -> 50x50x32, 3x3 stride 2 pad 1: the 32-byte vector path.
  Pool2dParams p;
  p.in_h = p.in_w = 100, p.c = 32, p.k_h = p.k_w = 3, p.stride_h = p.stride_w = 2;
  p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = 1, p.out_h = p.out_w = 50;
  std::mt19937 rng(7003);
  for (DType t : {DType::u8, DType::i8}) {
    p.in_type = p.out_type = t;
    ASSERT_EQ(validate_maxpool(p), "");
    const auto in = testing::random_bytes(rng, 100 * 100 * 32);
    std::vector<uint8_t> expected(50 * 50 * 32);
    maxpool_ref(p, in.data(), expected.data());
    for (Isa isa : testing::supported_isas()) {
      std::vector<uint8_t> out(expected.size(), 0x5A);
      testing::run_cores(
          testing::HostThreads::one, 8, 0,
          [&](const KernelCtx& ctx) { maxpool_ho(ctx, p, in.data(), out.data()); }, isa);
      EXPECT_EQ(out, expected) << isa_name(isa) << " " << dtype_name(t);
    }
  }
}

TEST(AvgPoolHo, MatchesReference) {
  check_pool_variant(true, 7002);
}

}  // namespace
}  // namespace wren::kernels
