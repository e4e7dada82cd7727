// A residual add with out_copies > 1 (a sum wider than 8 bits kept as
// channel copies): the copies by hand, their sum against a plain int64
// formula, and add_howo against add_ref on random shapes and core counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "core_runner.h"
#include "wren/kernels/add.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels {
namespace {

using testing::chance;
using testing::uniform;

TEST(AddCopies, UnclippedNemoSumSplitsIntoCopies) {
  // floor((x1*32 + x2*32) / 32) = x1 + x2 in [0, 510]: two u8 copies.
  AddParams p;
  p.pixels = 1, p.c = 3;
  p.in1 = {true, 32, 0, 0};
  p.in2 = {true, 32, 0, 0};
  p.out = {true, 1, 0, 5};
  p.out_copies = 2;
  const std::vector<uint8_t> a{1, 200, 255}, b{2, 81, 255};
  std::vector<uint8_t> y(6);
  ASSERT_EQ(validate_add(p), "");
  add_ref(p, a.data(), b.data(), y.data());
  EXPECT_EQ(y, (std::vector<uint8_t>{3, 0, 255, 26, 255, 255}));  // 3, 281, 510
  const AddRange r = add_sum_range(p);
  EXPECT_EQ(r.lo, 0);
  EXPECT_EQ(r.hi, 510);
}

TEST(AddCopies, SignedCopiesCoverNegativeSums) {
  AddParams p;
  p.pixels = 1, p.c = 2;
  p.in1_type = p.in2_type = p.out_type = DType::i8;
  p.lo = -128, p.hi = 127;
  p.out_copies = 3;
  const std::vector<int8_t> a{-128, 127}, b{-128, 127};
  std::vector<int8_t> y(6);
  ASSERT_EQ(validate_add(p), "");
  add_ref(p, a.data(), b.data(), y.data());
  EXPECT_EQ(y, (std::vector<int8_t>{-128, -128, 0, 127, 127, 0}));
}

TEST(AddCopies, ValidateBoundsCopiesAndClamp) {
  AddParams p;
  p.pixels = 1, p.c = 1;
  p.out_copies = 0;
  EXPECT_NE(validate_add(p), "");
  p.out_copies = kMaxAddCopies + 1;
  EXPECT_NE(validate_add(p), "");
  p.out_copies = 2;
  EXPECT_EQ(validate_add(p), "");
  p.hi = 300;  // a clamp outside the type would lose what the next copy holds
  EXPECT_NE(validate_add(p), "");
}

// The sum of the copies is the formula's value clamped to [k*lo, k*hi].
TEST(AddCopies, CopiesSumToTheClampedValue) {
  constexpr unsigned kSeed = 1717;
  std::mt19937 rng(kSeed);
  const DType types[] = {DType::u8, DType::i8};
  for (int i = 0; i < 200; ++i) {
    AddParams p;
    p.pixels = uniform(rng, 1, 40);
    p.c = uniform(rng, 1, 9);
    p.in1_type = types[uniform(rng, 0, 1)];
    p.in2_type = types[uniform(rng, 0, 1)];
    p.out_type = types[uniform(rng, 0, 1)];
    p.in1 = {chance(rng, 0.8), uniform(rng, -64, 64), uniform(rng, -64, 64), uniform(rng, 0, 4)};
    p.in2 = {chance(rng, 0.8), uniform(rng, -64, 64), uniform(rng, -64, 64), uniform(rng, 0, 4)};
    p.out = {chance(rng, 0.5), uniform(rng, 1, 64), 0, uniform(rng, 0, 6)};
    p.sum_shift = chance(rng, 0.3) ? uniform(rng, 1, 3) : 0;
    p.lo = dtype_min(p.out_type), p.hi = dtype_max(p.out_type);
    p.out_copies = uniform(rng, 1, kMaxAddCopies);
    ASSERT_EQ(validate_add(p), "") << "case " << i;
    const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
    const auto a = testing::random_bytes(rng, n), b = testing::random_bytes(rng, n);
    std::vector<uint8_t> y(n * static_cast<std::size_t>(p.out_copies));
    add_ref(p, a.data(), b.data(), y.data());
    const auto value = [](DType t, uint8_t byte) -> int64_t {
      return t == DType::i8 ? static_cast<int8_t>(byte) : byte;
    };
    const auto stage = [](const AddRequant& r, int64_t x) {
      return r.enabled ? (x * r.mul + r.add) >> r.shift : x;
    };
    const int64_t k = p.out_copies;
    for (std::size_t e = 0; e < n; ++e) {
      int64_t s = stage(
          p.out, (stage(p.in1, value(p.in1_type, a[e])) + stage(p.in2, value(p.in2_type, b[e]))) >>
                     p.sum_shift);
      s = std::clamp<int64_t>(s, k * p.lo, k * p.hi);
      int64_t sum = 0;
      for (int64_t j = 0; j < k; ++j) sum += value(p.out_type, y[e * k + j]);
      ASSERT_EQ(sum, s) << "case " << i << " element " << e << " copies " << k;
    }
  }
}

// add_howo's outputs for every ISA and core count 1..8 against add_ref.
void expect_howo_matches_ref(const AddParams& p, const std::vector<uint8_t>& a,
                             const std::vector<uint8_t>& b, const std::string& text) {
  const std::size_t n_out = static_cast<std::size_t>(p.pixels) * p.out_channels();
  std::vector<uint8_t> expected(n_out);
  add_ref(p, a.data(), b.data(), expected.data());
  for (Isa isa : testing::supported_isas()) {
    for (int cores = 1; cores <= 8; ++cores) {
      std::vector<uint8_t> out(n_out, 0x5A);
      testing::run_cores(
          testing::kAllHostThreads[cores % 3], cores, 0,
          [&](const KernelCtx& ctx) { add_howo(ctx, p, a.data(), b.data(), out.data()); }, isa);
      ASSERT_EQ(out, expected) << text << " cores " << cores << " " << isa_name(isa);
    }
  }
}

TEST(AddCopies, HowoMatchesReference) {
  constexpr unsigned kSeed = 4242;
  std::mt19937 rng(kSeed);
  const DType types[] = {DType::u8, DType::i8};
  for (int i = 0; i < 60; ++i) {
    AddParams p;
    p.pixels = chance(rng, 0.1) ? 1 : uniform(rng, 1, 50);
    p.c = uniform(rng, 1, 17);
    p.in1_type = types[uniform(rng, 0, 1)];
    p.in2_type = types[uniform(rng, 0, 1)];
    p.out_type = types[uniform(rng, 0, 1)];
    p.in1 = {true, uniform(rng, 1, 64), 0, uniform(rng, 0, 3)};
    p.in2 = {true, uniform(rng, 1, 64), 0, uniform(rng, 0, 3)};
    p.out = {chance(rng, 0.5), uniform(rng, 1, 64), 0, uniform(rng, 0, 6)};
    p.lo = uniform(rng, dtype_min(p.out_type), 0);
    p.hi = uniform(rng, 1, dtype_max(p.out_type));
    p.out_copies = uniform(rng, 2, kMaxAddCopies);
    const std::string text = "case " + std::to_string(i) + " pixels " + std::to_string(p.pixels) +
                             " c " + std::to_string(p.c) + " copies " +
                             std::to_string(p.out_copies);
    ASSERT_EQ(validate_add(p), "") << text;
    const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
    const std::size_t n_out = n * static_cast<std::size_t>(p.out_copies);
    const auto a = testing::random_bytes(rng, n), b = testing::random_bytes(rng, n);
    std::vector<uint8_t> expected(n_out);
    add_ref(p, a.data(), b.data(), expected.data());
    expect_howo_matches_ref(p, a, b, text);
    // One core of a team writes its own pixels' copies only.
    const int cores = uniform(rng, 2, 8), core = uniform(rng, 0, cores - 1);
    std::vector<uint8_t> out(n_out, 0x5A);
    add_howo(KernelCtx{core, cores, {}}, p, a.data(), b.data(), out.data());
    const Range px = split_range(p.pixels, core, cores);
    for (std::size_t e = 0; e < n_out; ++e) {
      const int pixel = static_cast<int>(e / (static_cast<std::size_t>(p.c) * p.out_copies));
      const bool mine = pixel >= px.begin && pixel < px.end;
      ASSERT_EQ(out[e], mine ? expected[e] : 0x5A) << text << " core " << core << " element " << e;
    }
  }
}

// NEMO's shape of copies (unclamped sums of two u8 maps, 2 u8 copies) and
// random ones, on maps long enough for the 16-element SIMD steps and their
// tails; the draws must reach both clamps, a copy past the first holding
// a nonzero rest, and the int32 path.
TEST(AddCopies, SimdPathMatchesReferenceAtTheClampsAndTheRest) {
  constexpr unsigned kSeed = 5151;
  std::mt19937 rng(kSeed);
  const DType types[] = {DType::u8, DType::i8};
  int at_lo = 0, at_hi = 0, rest = 0, int32 = 0;
  for (int i = 0; i < 80; ++i) {
    AddParams p;
    p.pixels = uniform(rng, 1, 120);
    p.c = uniform(rng, 1, 40);
    const bool nemo = i % 4 == 0;
    p.in1_type = nemo ? DType::u8 : types[uniform(rng, 0, 1)];
    p.in2_type = nemo ? DType::u8 : types[uniform(rng, 0, 1)];
    p.out_type = nemo ? DType::u8 : types[uniform(rng, 0, 1)];
    p.in1 = {true, uniform(rng, 1, 64), uniform(rng, -64, 64), uniform(rng, 0, 5)};
    p.in2 = {true, uniform(rng, 1, 64), uniform(rng, -64, 64), uniform(rng, 0, 5)};
    p.out = {chance(rng, 0.5), uniform(rng, 1, 64), uniform(rng, -200, 200), uniform(rng, 0, 6)};
    p.sum_shift = chance(rng, 0.3) ? uniform(rng, 1, 3) : 0;
    p.lo = uniform(rng, dtype_min(p.out_type), dtype_min(p.out_type) / 2);
    p.hi = uniform(rng, dtype_max(p.out_type) / 2, dtype_max(p.out_type));
    p.out_copies = nemo ? 2 : uniform(rng, 2, kMaxAddCopies);
    if (nemo)
      p = [&] {
        AddParams q = p;
        q.in1 = q.in2 = {true, 32, 0, 0};
        q.out = {true, 1, 0, 5};
        q.sum_shift = 0, q.lo = 0, q.hi = 255;
        return q;
      }();
    const std::string text = "case " + std::to_string(i) + " copies " +
                             std::to_string(p.out_copies) + " c " + std::to_string(p.c);
    ASSERT_EQ(validate_add(p), "") << text;
    const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
    const auto a = testing::random_bytes(rng, n), b = testing::random_bytes(rng, n);
    expect_howo_matches_ref(p, a, b, text);
    int32 += add_fits_int32(p);
    std::vector<uint8_t> y(n * static_cast<std::size_t>(p.out_copies));
    add_ref(p, a.data(), b.data(), y.data());
    const auto value = [&](uint8_t byte) -> int {
      return p.out_type == DType::i8 ? static_cast<int8_t>(byte) : byte;
    };
    for (std::size_t e = 0; e < y.size(); ++e) {
      at_lo += value(y[e]) == p.lo;
      at_hi += value(y[e]) == p.hi;
      rest += e % static_cast<std::size_t>(p.out_copies) > 0 && y[e] != 0;
    }
  }
  EXPECT_GT(at_lo, 100);
  EXPECT_GT(at_hi, 100);
  EXPECT_GT(rest, 100);
  EXPECT_GE(int32, 70);
}

// Sums near 2^31 with a negative upper clamp: the rest after the first copy
// leaves int32, so add_howo must take the int64 arithmetic and still match.
TEST(AddCopies, RestOutsideInt32FallsBackExactly) {
  AddParams p;
  p.pixels = 40, p.c = 3;
  p.in1_type = p.in2_type = DType::u8;
  p.out_type = DType::i8;
  p.in1 = p.in2 = {true, 4210752, 27, 0};  // 2 * (255 * mul + add) = 2^31 - 74
  p.lo = -128, p.hi = -120;
  p.out_copies = 2;
  ASSERT_EQ(validate_add(p), "");
  ASSERT_TRUE(add_fits_int32(p));  // the sum itself fits: only the rest does not
  std::mt19937 rng(7);
  auto a = testing::random_bytes(rng, 120), b = testing::random_bytes(rng, 120);
  a[0] = b[0] = 255;
  expect_howo_matches_ref(p, a, b, "rest outside int32");
}

}  // namespace
}  // namespace wren::kernels
