// Residual add: both dialects' formulas by hand, then add_howo against
// add_ref on random parameters for every core count and schedule.
#include "wren/kernels/add.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "core_runner.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels {
namespace {

using testing::chance;
using testing::uniform;
using testing::uniform64;

TEST(AddRef, NemoFloorOfWeightedSum) {
  // floor((x1*32 + x2*32) / 32) = x1 + x2, then clipped to [0, 255].
  AddParams p;
  p.pixels = 1, p.c = 3;
  p.in1 = {true, 32, 0, 0};
  p.in2 = {true, 32, 0, 0};
  p.out = {true, 1, 0, 5};
  const std::vector<uint8_t> a{1, 200, 0}, b{2, 100, 0};
  std::vector<uint8_t> y(3);
  ASSERT_EQ(validate_add(p), "");
  add_ref(p, a.data(), b.data(), y.data());
  EXPECT_EQ(y, (std::vector<uint8_t>{3, 255, 0}));
}

TEST(AddRef, QuantlabRequantizesEachInputWithFloor) {
  AddParams p;
  p.pixels = 2, p.c = 1;
  p.in1_type = DType::i8;
  p.in1 = {true, 3, -1, 1};  // r1 = floor((3x - 1) / 2)
  p.in2 = {};                // r2 = x2
  p.out = {true, 5, 2, 2};   // y = floor((5s + 2) / 4)
  p.lo = -10, p.hi = 100;
  p.out_type = DType::i8;
  const std::vector<int8_t> a{-3, 7};
  const std::vector<uint8_t> b{4, 9};
  std::vector<int8_t> y(2);
  ASSERT_EQ(validate_add(p), "");
  add_ref(p, a.data(), b.data(), y.data());
  // x1 = -3: r1 = floor(-10 / 2) = -5, s = -1, y = floor(-3 / 4) = -1.
  // x1 = 7:  r1 = floor(20 / 2) = 10, s = 19, y = floor(97 / 4) = 24.
  EXPECT_EQ(y, (std::vector<int8_t>{-1, 24}));
}

AddRequant random_stage(std::mt19937& rng) {
  AddRequant r;
  r.enabled = chance(rng, 0.7);
  r.shift = uniform(rng, 0, 24);
  r.mul = uniform64(rng, -(int64_t{1} << 20), int64_t{1} << 20);
  r.add = uniform64(rng, -(int64_t{1} << 30), int64_t{1} << 30);
  if (chance(rng, 0.1)) r = {true, 32, 0, 0};
  return r;
}

TEST(AddHowo, MatchesReference) {
  constexpr unsigned kSeed = 9001;
  std::mt19937 rng(kSeed);
  const DType types[] = {DType::u8, DType::i8};
  for (int i = 0; i < 250; ++i) {
    AddParams p;
    p.pixels = chance(rng, 0.1) ? 1 : uniform(rng, 1, 60);
    p.c = uniform(rng, 1, 17);
    p.in1_type = types[uniform(rng, 0, 1)];
    p.in2_type = types[uniform(rng, 0, 1)];
    p.out_type = types[uniform(rng, 0, 1)];
    p.in1 = random_stage(rng);
    p.in2 = random_stage(rng);
    p.out = random_stage(rng);
    p.lo = uniform(rng, -400, 200);
    p.hi = uniform(rng, p.lo, 400);
    const std::string text = "case " + std::to_string(i) + " seed " + std::to_string(kSeed) +
                             " pixels " + std::to_string(p.pixels) + " c " + std::to_string(p.c) +
                             " lo " + std::to_string(p.lo) + " hi " + std::to_string(p.hi);
    ASSERT_EQ(validate_add(p), "") << text;
    const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
    const auto a = testing::random_bytes(rng, n), b = testing::random_bytes(rng, n);
    std::vector<uint8_t> expected(n);
    add_ref(p, a.data(), b.data(), expected.data());
    for (int cores = 1; cores <= 8; ++cores) {
      for (auto host : testing::kAllHostThreads) {
        std::vector<uint8_t> out(n, 0x5A);
        testing::run_cores(host, cores, 0, [&](const KernelCtx& ctx) {
          add_howo(ctx, p, a.data(), b.data(), out.data());
        });
        ASSERT_EQ(out, expected) << text << " cores " << cores << " "
                                 << testing::host_threads_name(host);
      }
    }
    const int cores = uniform(rng, 2, 8), core = uniform(rng, 0, cores - 1);
    std::vector<uint8_t> out(n, 0x5A);
    add_howo(KernelCtx{core, cores, {}}, p, a.data(), b.data(), out.data());
    const Range px = split_range(p.pixels, core, cores);
    for (std::size_t e = 0; e < n; ++e) {
      const int pixel = static_cast<int>(e / p.c);
      const bool mine = pixel >= px.begin && pixel < px.end;
      ASSERT_EQ(out[e], mine ? expected[e] : 0x5A)
          << text << " core " << core << "/" << cores << " element " << e;
    }
  }
}

}  // namespace
}  // namespace wren::kernels
