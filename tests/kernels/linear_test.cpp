// Fully connected: a hand case, then linear_co against linear_ref.
#include "wren/kernels/linear.h"

#include <gtest/gtest.h>

#include <cstring>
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

TEST(LinearRef, DotProductPlusBias) {
  LinearParams p;
  p.in_features = 3, p.out_features = 2;
  const std::vector<uint8_t> in{1, 2, 255};
  const std::vector<int8_t> w{1, 1, 1, -128, 0, 2};
  const std::vector<int32_t> bias{10, -5};
  std::vector<int32_t> out(2);
  ASSERT_EQ(validate_linear(p), "");
  linear_ref(p, {in.data(), w.data(), bias.data(), {}, out.data()});
  EXPECT_EQ(out, (std::vector<int32_t>{268, -128 + 510 - 5}));
}

TEST(LinearRef, RequantizedOutput) {
  LinearParams p;
  p.in_features = 2, p.out_features = 1;
  p.in_type = DType::i8, p.out_type = DType::i8;
  const std::vector<int8_t> in{-100, 50};
  const std::vector<int8_t> w{100, 1};
  const Requant rq = Requant::from_quantlab({1}, {0}, 4, -128, 127);
  int8_t out = 0;
  linear_ref(p, {in.data(), w.data(), nullptr, rq.view(), &out});
  EXPECT_EQ(out, -128);  // floor(-9950 / 16) = -622, saturated
}

TEST(LinearCo, MatchesReference) {
  constexpr unsigned kSeed = 5150;
  std::mt19937 rng(kSeed);
  const DType outs[] = {DType::i32, DType::u8, DType::i8};
  for (int i = 0; i < 200; ++i) {
    LinearParams p;
    p.in_features = chance(rng, 0.1) ? 1 : uniform(rng, 1, 300);
    p.out_features = chance(rng, 0.1) ? 1 : uniform(rng, 1, 19);
    p.in_type = chance(rng, 0.5) ? DType::u8 : DType::i8;
    p.out_type = outs[uniform(rng, 0, 2)];
    ASSERT_EQ(validate_linear(p), "");
    const auto in = testing::random_bytes(rng, p.in_features);
    const auto w =
        testing::random_weights(rng, static_cast<std::size_t>(p.in_features) * p.out_features);
    std::vector<int32_t> bias;
    if (chance(rng, 0.7)) {
      for (int o = 0; o < p.out_features; ++o) bias.push_back(uniform(rng, -100000, 100000));
    }
    const Requant rq = testing::random_requant(rng, p.out_features,
                                               p.out_type == DType::i32 ? DType::u8 : p.out_type);
    const std::string text = "seed " + std::to_string(kSeed) + " case " + std::to_string(i) +
                             " in " + std::to_string(p.in_features) + " out " +
                             std::to_string(p.out_features) + " " + dtype_name(p.in_type) + "->" +
                             dtype_name(p.out_type) + " " + testing::describe(rq);
    const std::size_t bytes = static_cast<std::size_t>(p.out_features) * dtype_bytes(p.out_type);
    auto data = [&](void* out) {
      return LinearData{in.data(), w.data(), bias.empty() ? nullptr : bias.data(), rq.view(), out};
    };
    std::vector<uint8_t> expected(bytes);
    linear_ref(p, data(expected.data()));
    for (int cores = 1; cores <= 8; ++cores) {
      for (auto host : testing::kAllHostThreads) {
        std::vector<uint8_t> out(bytes, 0x5A);
        testing::run_cores(host, cores, 0,
                           [&](const KernelCtx& ctx) { linear_co(ctx, p, data(out.data())); });
        ASSERT_EQ(out, expected) << text << " cores " << cores << " "
                                 << testing::host_threads_name(host);
      }
    }
    const int cores = uniform(rng, 2, 8), core = uniform(rng, 0, cores - 1);
    std::vector<uint8_t> out(bytes, 0x5A);
    linear_co(KernelCtx{core, cores, {}}, p, data(out.data()));
    const Range mine = split_range(p.out_features, core, cores);
    for (std::size_t b = 0; b < bytes; ++b) {
      const int o = static_cast<int>(b / dtype_bytes(p.out_type));
      const bool owned = o >= mine.begin && o < mine.end;
      ASSERT_EQ(out[b], owned ? expected[b] : 0x5A) << text << " core " << core << "/" << cores;
    }
  }
}

}  // namespace
}  // namespace wren::kernels
