// Pooling, residual add and fully connected on the PULP-Dronet shapes, in
// elements/s (MAC/s for the linear layer), reference against the split
// variant with all cores' shares run serially on one thread.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "wren/kernels/add.h"
#include "wren/kernels/linear.h"
#include "wren/kernels/pool.h"

namespace wren::kernels {
namespace {

std::vector<uint8_t> random_bytes(std::size_t n) {
  std::mt19937 rng(2);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>(rng());
  return v;
}

Pool2dParams dronet_maxpool() {  // 100x100x32 -> 50x50x32, 3x3 stride 2
  Pool2dParams p;
  p.in_h = p.in_w = 100, p.c = 32;
  p.k_h = p.k_w = 3, p.stride_h = p.stride_w = 2;
  p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = 1;
  p.out_h = p.out_w = 50;
  return p;
}

void BM_maxpool(benchmark::State& state) {
  const Pool2dParams p = dronet_maxpool();
  const int cores = static_cast<int>(state.range(0));
  const auto in = random_bytes(static_cast<std::size_t>(p.in_h) * p.in_w * p.c);
  std::vector<uint8_t> out(static_cast<std::size_t>(p.out_h) * p.out_w * p.c);
  for (auto _ : state) {
    if (cores == 0) {
      maxpool_ref(p, in.data(), out.data());
    } else {
      for (int c = 0; c < cores; ++c) maxpool_ho(KernelCtx{c, cores, {}}, p, in.data(), out.data());
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["out elem/s"] = benchmark::Counter(
      static_cast<double>(out.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
// Argument 0 = the reference, n = maxpool_ho with n cores run serially.
BENCHMARK(BM_maxpool)->Arg(0)->Arg(1)->Arg(8);

void BM_add(benchmark::State& state) {
  AddParams p;
  p.pixels = 25 * 25, p.c = 32;
  p.in1 = {true, 32, 0, 0};
  p.in2 = {true, 32, 0, 0};
  p.out = {true, 1, 0, 5};
  const int cores = static_cast<int>(state.range(0));
  const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
  const auto a = random_bytes(n), b = random_bytes(n);
  std::vector<uint8_t> out(n);
  for (auto _ : state) {
    if (cores == 0) {
      add_ref(p, a.data(), b.data(), out.data());
    } else {
      for (int c = 0; c < cores; ++c)
        add_howo(KernelCtx{c, cores, {}}, p, a.data(), b.data(), out.data());
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["elem/s"] =
      benchmark::Counter(static_cast<double>(n) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_add)->Arg(0)->Arg(1)->Arg(8);

void BM_linear(benchmark::State& state) {
  LinearParams p;
  p.in_features = 7 * 7 * 128, p.out_features = 2;
  const int cores = static_cast<int>(state.range(0));
  const auto in = random_bytes(p.in_features);
  const auto wb = random_bytes(static_cast<std::size_t>(p.in_features) * p.out_features);
  const std::vector<int8_t> w(wb.begin(), wb.end());
  std::vector<int32_t> out(p.out_features);
  const LinearData d{in.data(), w.data(), nullptr, {}, out.data()};
  for (auto _ : state) {
    if (cores == 0) {
      linear_ref(p, d);
    } else {
      for (int c = 0; c < cores; ++c) linear_co(KernelCtx{c, cores, {}}, p, d);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["MAC/s"] =
      benchmark::Counter(static_cast<double>(p.in_features) * p.out_features * state.iterations(),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_linear)->Arg(0)->Arg(1)->Arg(2);

}  // namespace
}  // namespace wren::kernels
