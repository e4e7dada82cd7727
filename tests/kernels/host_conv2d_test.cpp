// The host convolution (fast mode) against conv2d_ref on random shapes, for
// every ISA this CPU has, u8 and i8 inputs, 8-bit and int32 outputs, with
// and without partial sums, for several core splits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "random_requant.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/host/conv2d_host.h"

namespace wren::kernels {
namespace {

using host::Isa;

struct Case {
  Conv2dParams p;
  std::vector<uint8_t> in;
  std::vector<int8_t> w;
  std::vector<int32_t> acc_in;
  Requant rq;
};

Case random_case(std::mt19937& rng) {
  const auto u = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Case c;
  Conv2dParams& p = c.p;
  p.in_h = u(1, 14), p.in_w = u(1, 14), p.in_c = u(1, 40);
  p.k_h = u(1, std::min(5, p.in_h + 2)), p.k_w = u(1, std::min(5, p.in_w + 2));
  p.stride_h = u(1, 3), p.stride_w = u(1, 3);
  p.pad_top = u(0, p.k_h - 1), p.pad_bottom = u(0, p.k_h - 1);
  p.pad_left = u(0, p.k_w - 1), p.pad_right = u(0, p.k_w - 1);
  if (p.in_h + p.pad_top + p.pad_bottom < p.k_h) p.pad_bottom = p.k_h - p.in_h - p.pad_top;
  if (p.in_w + p.pad_left + p.pad_right < p.k_w) p.pad_right = p.k_w - p.in_w - p.pad_left;
  p.out_h = (p.in_h + p.pad_top + p.pad_bottom - p.k_h) / p.stride_h + 1;
  p.out_w = (p.in_w + p.pad_left + p.pad_right - p.k_w) / p.stride_w + 1;
  p.out_c = u(1, 70);
  p.in_type = u(0, 1) ? DType::u8 : DType::i8;
  const int out = u(0, 2);
  p.out_type = out == 0 ? DType::u8 : out == 1 ? DType::i8 : DType::i32;
  c.in.resize(static_cast<std::size_t>(p.in_h) * p.in_w * p.in_c);
  for (auto& v : c.in) v = static_cast<uint8_t>(rng());
  c.w.resize(static_cast<std::size_t>(p.out_c) * p.k_h * p.k_w * p.in_c);
  for (auto& v : c.w) v = static_cast<int8_t>(rng());
  if (u(0, 1)) {
    c.acc_in.resize(static_cast<std::size_t>(p.out_h) * p.out_w * p.out_c);
    for (auto& v : c.acc_in) v = static_cast<int32_t>(rng());
  }
  c.rq = testing::random_requant(rng, p.out_c, p.out_type == DType::i32 ? DType::u8 : p.out_type);
  return c;
}

std::vector<uint8_t> run_ref(const Case& c) {
  std::vector<uint8_t> out(static_cast<std::size_t>(c.p.out_h) * c.p.out_w * c.p.out_c *
                           dtype_bytes(c.p.out_type));
  conv2d_ref(c.p, Conv2dData{c.in.data(), c.w.data(), c.acc_in.empty() ? nullptr : c.acc_in.data(),
                             c.rq.view(), out.data()});
  return out;
}

// How run_host prepares the requantization: per call, once for this case's
// requant (the fast mode's bind), or once for another one (must not be used).
enum class Prepare { none, same, other };

std::vector<uint8_t> run_host(const Case& c, Isa isa, int cores, Prepare prepare = Prepare::none) {
  host::PackedConv2d packed = host::pack_conv2d(c.p, c.w.data(), isa);
  Requant other = c.rq;
  other.shift = c.rq.shift == 0 ? 1 : c.rq.shift - 1;
  if (prepare != Prepare::none && c.p.out_type != DType::i32)
    host::prepare_requant(packed, prepare == Prepare::same ? c.rq.view() : other.view(),
                          !c.acc_in.empty());
  std::vector<uint8_t> out(
      static_cast<std::size_t>(c.p.out_h) * c.p.out_w * c.p.out_c * dtype_bytes(c.p.out_type),
      0xCD);
  const std::size_t per_core = host::host_conv2d_scratch_bytes(packed);
  std::vector<std::byte> scratch(per_core * static_cast<std::size_t>(cores));
  const Conv2dData d{c.in.data(), nullptr, c.acc_in.empty() ? nullptr : c.acc_in.data(),
                     c.rq.view(), out.data()};
  for (int core = 0; core < cores; ++core) {
    host::host_conv2d(KernelCtx{core, cores, std::span(scratch.data() + core * per_core, per_core)},
                      packed, d);
  }
  return out;
}

TEST(HostConv2d, EveryIsaMatchesTheReferenceOnRandomShapes) {
  std::mt19937 rng(424242);
  int isas = 0;
  for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
    if (!host::isa_supported(isa)) continue;
    ++isas;
    for (int n = 0; n < 150; ++n) {
      const Case c = random_case(rng);
      ASSERT_EQ(validate_conv2d(c.p), "");
      const std::vector<uint8_t> expected = run_ref(c);
      const int cores = 1 + n % 4;
      const Prepare prepare = static_cast<Prepare>(n % 3);
      EXPECT_EQ(run_host(c, isa, cores, prepare), expected)
          << host::isa_name(isa) << " case " << n << " " << c.p.in_h << "x" << c.p.in_w << "x"
          << c.p.in_c << " k " << c.p.k_h << "x" << c.p.k_w << " s " << c.p.stride_h << ","
          << c.p.stride_w << " out_c " << c.p.out_c << " in " << dtype_name(c.p.in_type) << " out "
          << dtype_name(c.p.out_type) << " cores " << cores << " prepare " << n % 3;
    }
  }
  EXPECT_GE(isas, 1);
}

TEST(HostConv2d, ExtremeInputsAreExact) {
  // All-max magnitudes: i8 inputs of -128 with weights of -128 stress the +128 offset.
  for (DType in_type : {DType::u8, DType::i8}) {
    Case c;
    c.p.in_h = c.p.in_w = 6, c.p.in_c = 37, c.p.out_h = c.p.out_w = 6, c.p.out_c = 33;
    c.p.k_h = c.p.k_w = 3, c.p.pad_top = c.p.pad_left = c.p.pad_bottom = c.p.pad_right = 1;
    c.p.in_type = in_type, c.p.out_type = DType::i32;
    c.in.assign(6 * 6 * 37, in_type == DType::u8 ? 255 : 0x80);
    c.w.assign(33 * 9 * 37, -128);
    const std::vector<uint8_t> expected = run_ref(c);
    for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
      if (!host::isa_supported(isa)) continue;
      EXPECT_EQ(run_host(c, isa, 3), expected) << host::isa_name(isa);
    }
  }
}

// The extremes of every product (0 and 255, or -128 and 127, times -128 and
// 127: a u8 x s8 pair reaches 2 * 255 * 128 = 65280, past int16), odd
// channel counts (partial 16-channel blocks) and the requant corners the
// AVX2 epilogue's biased shift must get right: shift 0 and 62, multipliers
// of +-(2^31 - 1) and 0, adds of +-(2^61 - 1), lo == hi, bounds past the type.
TEST(HostConv2d, ExtremeProductsAndRequantCornersAreExact) {
  constexpr int64_t kMul = (int64_t{1} << 31) - 1, kAdd = (int64_t{1} << 61) - 1;
  struct Corner {
    int shift;
    int64_t mul, add;
    int32_t lo, hi;
  };
  const Corner corners[] = {{0, 1, 0, 0, 255},
                            {0, kMul, 0, -1000, 1000},
                            {0, -kMul, 5, -128, 255},
                            {62, kMul, kAdd, 0, 255},
                            {62, -kMul, -kAdd, -128, 127},
                            {31, kMul, -kAdd, 0, 255},
                            {17, 0, 12345 << 17, 0, 255},
                            {9, 300, -40000, 77, 77},
                            {1, -3, kAdd, -5000, 5000},
                            {45, kMul, 1, 0, 0}};
  std::mt19937 rng(77);
  int n = 0;
  for (DType in_type : {DType::u8, DType::i8}) {
    for (DType out_type : {DType::u8, DType::i8, DType::i32}) {
      for (int out_c : {1, 7, 15, 17, 33}) {
        for (const Corner& k : corners) {
          Case c;
          Conv2dParams& p = c.p;
          p.in_h = 5, p.in_w = 9, p.in_c = 3 + n % 5, p.out_c = out_c;
          p.k_h = p.k_w = 3, p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = 1;
          p.stride_h = 1 + n % 2, p.stride_w = 1;
          p.out_h = (5 + 2 - 3) / p.stride_h + 1, p.out_w = 9;
          p.in_type = in_type, p.out_type = out_type;
          // Inputs and weights at their extremes, in runs so that both
          // elements of a pair share a sign, and mixed.
          const uint8_t lo_in = in_type == DType::u8 ? 0 : 0x80,
                        hi_in = in_type == DType::u8 ? 255 : 127;
          c.in.resize(static_cast<std::size_t>(p.in_h) * p.in_w * p.in_c);
          for (std::size_t i = 0; i < c.in.size(); ++i)
            c.in[i] = (i / 7) % 3 == 2 ? lo_in : (rng() % 4 ? hi_in : lo_in);
          c.w.resize(static_cast<std::size_t>(out_c) * 9 * p.in_c);
          for (std::size_t i = 0; i < c.w.size(); ++i)
            c.w[i] = (i / 5) % 2 ? int8_t{-128} : (rng() % 3 ? int8_t{127} : int8_t{-128});
          if (n % 3 == 0) {
            c.acc_in.resize(static_cast<std::size_t>(p.out_h) * p.out_w * out_c);
            for (auto& v : c.acc_in) v = static_cast<int32_t>(rng());
          }
          c.rq.shift = k.shift, c.rq.lo = k.lo, c.rq.hi = k.hi;
          for (int o = 0; o < (n % 2 ? out_c : 1); ++o) {
            c.rq.mul.push_back(o % 2 ? -k.mul : k.mul);
            c.rq.add.push_back(k.add);
          }
          ASSERT_EQ(validate_conv2d(p), "");
          ASSERT_EQ(validate_requant(c.rq, out_c), "");
          const std::vector<uint8_t> expected = run_ref(c);
          for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
            if (!host::isa_supported(isa)) continue;
            EXPECT_EQ(run_host(c, isa, 1 + n % 3), expected)
                << host::isa_name(isa) << " " << dtype_name(in_type) << "->" << dtype_name(out_type)
                << " out_c " << out_c << " " << testing::describe(c.rq);
          }
          ++n;
        }
      }
    }
  }
}

// The PULP-Dronet first layer (one channel, 5x5 stride 2, pad 2): rows of
// 5 bytes, the short-row unfold, windows cut by the padding on every side.
TEST(HostConv2d, DronetFirstLayerShapeMatchesReference) {
  std::mt19937 rng(4243);
  for (DType in_type : {DType::u8, DType::i8}) {
    for (DType out_type : {DType::u8, DType::i32}) {
      Case c;
      Conv2dParams& p = c.p;
      p.in_h = 41, p.in_w = 37, p.in_c = 1, p.out_c = 32;
      p.k_h = p.k_w = 5, p.stride_h = p.stride_w = 2;
      p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = 2;
      p.out_h = 21, p.out_w = 19;
      p.in_type = in_type, p.out_type = out_type;
      c.in.resize(41 * 37);
      for (auto& v : c.in) v = static_cast<uint8_t>(rng());
      c.w.resize(32 * 25);
      for (auto& v : c.w) v = static_cast<int8_t>(rng());
      c.rq = testing::random_requant(rng, 32, out_type == DType::i32 ? DType::u8 : out_type);
      ASSERT_EQ(validate_conv2d(p), "");
      const std::vector<uint8_t> expected = run_ref(c);
      for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
        if (!host::isa_supported(isa)) continue;
        for (int cores : {1, 4}) {
          EXPECT_EQ(run_host(c, isa, cores), expected)
              << host::isa_name(isa) << " " << dtype_name(in_type) << "->" << dtype_name(out_type)
              << " cores " << cores;
        }
      }
    }
  }
}

// The AVX2 row layout (in_c * k_w <= 16, at least 6 output columns: each
// output row's input rows widened once and read in place) on random shapes
// of its domain: odd and even row lengths (zero-weight pad tap), windows cut
// by every padding, strides 1..3, partial 6-pixel blocks at row ends, core
// splits that start and end mid-row, partial sums and every output type.
TEST(HostConv2d, RowLayoutMatchesTheReferenceOnRandomShapes) {
  std::mt19937 rng(5151);
  const auto u = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  int rows_seen = 0, paired_seen = 0;
  for (int n = 0; n < 120; ++n) {
    Case c = random_case(rng);
    Conv2dParams& p = c.p;
    p.in_c = u(1, 4);
    p.k_w = u(1, std::min(7, 16 / p.in_c)), p.k_h = u(1, 7);
    p.stride_h = u(1, 3), p.stride_w = u(1, 3);
    p.pad_top = u(0, p.k_h - 1), p.pad_bottom = u(0, p.k_h - 1);
    p.pad_left = u(0, p.k_w - 1), p.pad_right = u(0, p.k_w - 1);
    p.in_h = u(std::max(1, p.k_h - p.pad_top - p.pad_bottom), 20);
    p.in_w = u(std::max(6 * p.stride_w + p.k_w, 8), 48);
    p.out_h = (p.in_h + p.pad_top + p.pad_bottom - p.k_h) / p.stride_h + 1;
    p.out_w = (p.in_w + p.pad_left + p.pad_right - p.k_w) / p.stride_w + 1;
    c.in.resize(static_cast<std::size_t>(p.in_h) * p.in_w * p.in_c);
    for (auto& v : c.in) v = static_cast<uint8_t>(rng());
    c.w.resize(static_cast<std::size_t>(p.out_c) * p.k_h * p.k_w * p.in_c);
    for (auto& v : c.w) v = static_cast<int8_t>(rng());
    if (!c.acc_in.empty()) {
      c.acc_in.resize(static_cast<std::size_t>(p.out_h) * p.out_w * p.out_c);
      for (auto& v : c.acc_in) v = static_cast<int32_t>(rng());
    }
    ASSERT_EQ(validate_conv2d(p), "");
    const std::vector<uint8_t> expected = run_ref(c);
    const int cores = 1 + n % 8;
    for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
      if (!host::isa_supported(isa)) continue;
      if (isa == Isa::avx2) {
        const host::PackedConv2d packed = host::pack_conv2d(p, c.w.data(), isa);
        ASSERT_GT(packed.row_taps, 0);
        // Odd kernel rows pair up (tap t of row 2j with tap t of row 2j + 1).
        ASSERT_EQ(packed.row_pairs, p.in_c * p.k_w % 2 == 1 ? p.k_h / 2 : 0);
        ++rows_seen;
        paired_seen += packed.row_pairs > 0;
      }
      EXPECT_EQ(run_host(c, isa, cores), expected)
          << host::isa_name(isa) << " case " << n << " " << p.in_h << "x" << p.in_w << "x" << p.in_c
          << " k " << p.k_h << "x" << p.k_w << " s " << p.stride_h << "," << p.stride_w << " pad "
          << p.pad_top << "," << p.pad_bottom << "," << p.pad_left << "," << p.pad_right
          << " out_c " << p.out_c << " cores " << cores;
    }
  }
  if (host::isa_supported(Isa::avx2)) {
    EXPECT_EQ(rows_seen, 120);
    EXPECT_GE(paired_seen, 20);
  }
}

// The AVX2 epilogue requantizes a group of 8 channels in int32 when every
// window sum (at most sum |w| * the largest input) times |mul| plus |add|
// fits int32. Inputs at their extreme and weights of one sign make the sum
// reach that bound, and mul and add put the bound exactly at 2^31 - 1
// (int32 form) or one past it (int64 form), with either sign, at shifts
// 0, 1, 30, 31 (sign only left) and 40.
TEST(HostConv2d, Int32RequantBoundaryIsExact) {
  constexpr int64_t kLimit = (int64_t{1} << 31) - 1;
  int n = 0;
  for (int in_c : {1, 8}) {
    for (DType in_type : {DType::u8, DType::i8}) {
      for (int past : {0, 1}) {
        for (int shift : {0, 1, 30, 31, 40}) {
          Case c;
          Conv2dParams& p = c.p;
          p.in_h = p.in_w = 10, p.in_c = in_c, p.k_h = p.k_w = 3, p.out_h = p.out_w = 8;
          p.out_c = 16 + 3, p.in_type = in_type, p.out_type = n % 2 ? DType::i8 : DType::u8;
          c.in.assign(static_cast<std::size_t>(10 * 10 * in_c), in_type == DType::u8 ? 255 : 0x80);
          const int64_t max_input = in_type == DType::u8 ? 255 : 128;
          c.rq.shift = shift, c.rq.lo = -1000, c.rq.hi = 1000;
          for (int o = 0; o < p.out_c; ++o) {
            const int8_t w = o % 3 == 0 ? int8_t{-128} : static_cast<int8_t>(127 - 9 * o);
            for (int i = 0; i < 9 * in_c; ++i) c.w.push_back(w);
            const int64_t bound = 9 * in_c * max_input * (w < 0 ? -w : w);
            const int64_t mul = std::max<int64_t>(1, kLimit / bound / (1 + o % 4));
            const int64_t add = kLimit - bound * mul + past;
            c.rq.mul.push_back(o % 2 ? -mul : mul);
            c.rq.add.push_back(o % 4 == 1 ? -add : add);
          }
          ASSERT_EQ(validate_conv2d(p), "");
          ASSERT_EQ(validate_requant(c.rq, p.out_c), "");
          const std::vector<uint8_t> expected = run_ref(c);
          for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
            if (!host::isa_supported(isa)) continue;
            EXPECT_EQ(run_host(c, isa, 1 + n % 3), expected)
                << host::isa_name(isa) << " in_c " << in_c << " " << dtype_name(in_type) << " past "
                << past << " shift " << shift;
          }
          ++n;
        }
      }
    }
  }
}

// The AVX2 epilogue's high form (a group whose |acc * mul + add| stays below
// 2^(31 + s) and whose mul * 2^(32 - s) fits int32 takes the high dword of
// (acc * mul + add) * 2^(32 - s)): window sums at their bound with mul or add
// exactly at either limit and one past it, both signs, partial sums (bounded
// by int32 alone), shifts below, at and above 32, results inside the output
// range, and clamp bounds past the type (the bare form: the store's
// saturation clamps) or inside it at either end.
TEST(HostConv2d, HighRequantBoundaryIsExact) {
  constexpr int64_t kInt32Max = (int64_t{1} << 31) - 1, kAddMax = (int64_t{1} << 61) - 1;
  int n = 0;
  for (DType in_type : {DType::u8, DType::i8}) {
    for (int past : {0, 1}) {
      for (int shift : {1, 8, 24, 30, 31, 32, 33, 50}) {
        for (int kind = 0; kind < 5; ++kind) {
          // Each group of 8 channels either passes or fails as a whole; kind
          // 4 puts the results inside the output range (no saturation).
          const bool partial = kind == 2 || kind == 3, at_mul_limit = kind == 1 || kind == 3;
          const bool mid = kind == 4;
          Case c;
          Conv2dParams& p = c.p;
          p.in_h = p.in_w = 9, p.in_c = 5, p.k_h = p.k_w = 3, p.out_h = p.out_w = 7;
          p.out_c = 24 + 5, p.in_type = in_type, p.out_type = n % 2 ? DType::i8 : DType::u8;
          c.in.assign(9 * 9 * 5, in_type == DType::u8 ? 255 : 0x80);
          if (partial) {
            c.acc_in.resize(7 * 7 * static_cast<std::size_t>(p.out_c));
            for (std::size_t i = 0; i < c.acc_in.size(); ++i)
              c.acc_in[i] = i % 3 ? INT32_MIN + static_cast<int32_t>(i) : INT32_MAX;
          }
          const int64_t max_input = in_type == DType::u8 ? 255 : 128;
          const int l = std::max(0, 32 - shift);
          const int64_t limit = INT64_MAX >> l, mul_limit = kInt32Max >> l;
          // Bounds past the type (the store's saturation clamps) or inside it.
          c.rq.shift = shift, c.rq.lo = -100000, c.rq.hi = 100000;
          if (n % 4 >= 2) c.rq.lo = -5, c.rq.hi = n % 4 == 2 ? 100 : 100000;
          for (int o = 0; o < p.out_c; ++o) {
            const int8_t w = o % 3 == 0 ? int8_t{-128} : static_cast<int8_t>(127 - 5 * o);
            for (int i = 0; i < 45; ++i) c.w.push_back(w);
            // With partial sums the sum may be anything in int32 (2^31 at most).
            const int64_t sum = partial ? int64_t{1} << 31 : 45 * max_input * (w < 0 ? -w : w);
            int64_t mul = 0, add = 0;
            if (mid) {  // |result| ~ 150
              const double scaled = std::ldexp(150.0, shift) / static_cast<double>(sum);
              mul = static_cast<int64_t>(std::clamp(scaled, 1.0, static_cast<double>(kInt32Max)));
              add = 0;
            } else if (at_mul_limit) {  // mul * 2^l at the int32 limit
              mul = std::min(mul_limit + past, kInt32Max);
              add = past ? 7 : -7;
            } else {  // |acc * mul + add| at the limit
              mul = std::max<int64_t>(1, std::min(mul_limit, limit / sum) / (1 + o % 3));
              add = std::min(limit - sum * mul + past, kAddMax);
            }
            c.rq.mul.push_back(o % 2 ? -mul : mul);
            c.rq.add.push_back(o % 5 == 1 ? -add : add);
          }
          ASSERT_EQ(validate_conv2d(p), "");
          ASSERT_EQ(validate_requant(c.rq, p.out_c), "");
          const std::vector<uint8_t> expected = run_ref(c);
          for (Isa isa : {Isa::portable, Isa::avx2, Isa::avx512_vnni}) {
            if (!host::isa_supported(isa)) continue;
            EXPECT_EQ(run_host(c, isa, 1 + n % 3, static_cast<Prepare>(n % 3)), expected)
                << host::isa_name(isa) << " " << dtype_name(in_type) << " past " << past
                << " shift " << shift << " kind " << kind;
          }
          ++n;
        }
      }
    }
  }
}

// Which layout AVX2 packs: rows for short kernel rows on maps >= 6 wide.
TEST(HostConv2d, RowLayoutIsChosenForShortKernelRows) {
  if (!host::isa_supported(Isa::avx2)) GTEST_SKIP() << "no AVX2";
  Conv2dParams p;
  p.in_h = p.in_w = 20, p.out_h = p.out_w = 16, p.k_h = p.k_w = 5, p.out_c = 8;
  std::vector<int8_t> w(8 * 25 * 4);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = static_cast<int8_t>(i % 7) - 3;  // unrepeated
  p.in_c = 1;
  EXPECT_EQ(host::pack_conv2d(p, w.data(), Isa::avx2).row_taps, 6);
  EXPECT_EQ(host::pack_conv2d(p, w.data(), Isa::avx2).row_pairs, 2);  // 2 * 5 + 3 steps
  p.in_c = 3;
  EXPECT_EQ(host::pack_conv2d(p, w.data(), Isa::avx2).row_taps, 16);
  p.in_c = 4;  // 20 taps a row: columns
  EXPECT_EQ(host::pack_conv2d(p, w.data(), Isa::avx2).row_taps, 0);
  p.in_c = 1, p.in_w = 9, p.out_w = 5;  // narrower than a block: columns
  EXPECT_EQ(host::pack_conv2d(p, w.data(), Isa::avx2).row_taps, 0);
}

// Weights repeated over groups of k input channels (the consumers of an
// add's out_copies): AVX2 sums each group while unfolding and multiplies
// once; the reference's bits on random shapes, both layouts, every input
// extreme (k * 255 or k * -128 per group), partial sums and core counts.
// One weight off the pattern packs the channels unsummed.
TEST(HostConv2d, RepeatedWeightsSumTheInputCopiesExactly) {
  if (!host::isa_supported(Isa::avx2)) GTEST_SKIP() << "no AVX2";
  std::mt19937 rng(8086);
  const auto u = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  int rows = 0, columns = 0;
  for (int n = 0; n < 150; ++n) {
    Case c = random_case(rng);
    Conv2dParams& p = c.p;
    const int k = n % 4 == 0 ? 2 : u(2, 8);
    const int logical = u(1, 12);
    p.in_c = logical * k;
    c.in.resize(static_cast<std::size_t>(p.in_h) * p.in_w * p.in_c);
    const int fill = u(0, 3);  // random, all maximal, all minimal, all 0
    for (auto& v : c.in) {
      v = fill == 0 ? static_cast<uint8_t>(rng()) : fill == 1 ? 255 : fill == 2 ? 0x80 : 0;
      if (fill == 1 && p.in_type == DType::i8) v = 127;
    }
    c.w.resize(static_cast<std::size_t>(p.out_c) * p.k_h * p.k_w * p.in_c);
    for (std::size_t i = 0; i < c.w.size(); i += static_cast<std::size_t>(k)) {
      const auto w = static_cast<int8_t>(u(0, 3) == 0 ? -128 : static_cast<int>(rng() % 256) - 128);
      for (int j = 0; j < k; ++j) c.w[i + static_cast<std::size_t>(j)] = w;
    }
    ASSERT_EQ(validate_conv2d(p), "") << "case " << n;
    const std::string text = "case " + std::to_string(n) + " copies " + std::to_string(k) +
                             " in_c " + std::to_string(p.in_c) + " k " + std::to_string(p.k_h) +
                             "x" + std::to_string(p.k_w) + " in " + dtype_name(p.in_type);
    const host::PackedConv2d packed = host::pack_conv2d(p, c.w.data(), Isa::avx2);
    ASSERT_EQ(packed.in_copies % k, 0) << text;
    (packed.row_taps > 0 ? rows : columns) += 1;
    EXPECT_EQ(run_host(c, Isa::avx2, 1 + n % 3, static_cast<Prepare>(n % 3)), run_ref(c)) << text;
    c.w[1] = static_cast<int8_t>(c.w[1] ^ 1);
    ASSERT_EQ(host::pack_conv2d(p, c.w.data(), Isa::avx2).in_copies, 1) << text;
    EXPECT_EQ(run_host(c, Isa::avx2, 2), run_ref(c)) << text << " unrepeated";
  }
  EXPECT_GE(rows, 10);
  EXPECT_GE(columns, 10);
}

TEST(HostConv2d, OnlyDenseConvolutionsAreSupported) {
  Conv2dParams p;
  p.in_h = p.in_w = p.out_h = p.out_w = 4, p.in_c = p.out_c = 8, p.groups = 8;
  EXPECT_FALSE(host::host_conv2d_supports(p));
  p.groups = 1;
  EXPECT_TRUE(host::host_conv2d_supports(p));
  EXPECT_TRUE(host::isa_supported(Isa::portable));
  EXPECT_TRUE(host::isa_supported(host::best_isa()));
}

}  // namespace
}  // namespace wren::kernels
