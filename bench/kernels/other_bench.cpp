// Pooling, residual add and fully connected on the PULP-Dronet shapes, in
// elements/s (MAC/s for the linear layer): the reference, then the split
// variant with all cores' shares run serially on one thread, at every SIMD
// level. x_ref is the speed-up over the reference (timed once at start-up).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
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

double best_seconds(const std::function<void()>& fn) {
  double best = 1e9;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

void set_ratio(benchmark::State& state, double ref_seconds) {
  state.counters["x_ref"] = benchmark::Counter(
      ref_seconds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

Pool2dParams dronet_maxpool() {  // 100x100x32 -> 50x50x32, 3x3 stride 2
  Pool2dParams p;
  p.in_h = p.in_w = 100, p.c = 32;
  p.k_h = p.k_w = 3, p.stride_h = p.stride_w = 2;
  p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = 1;
  p.out_h = p.out_w = 50;
  return p;
}

AddParams dronet_add() {  // NEMO's floor((x1 * 32 + x2 * 32) / 32) on 25x25x32
  AddParams p;
  p.pixels = 25 * 25, p.c = 32;
  p.in1 = {true, 32, 0, 0};
  p.in2 = {true, 32, 0, 0};
  p.out = {true, 1, 0, 5};
  return p;
}

void bench_maxpool(benchmark::State& state, int cores, Isa isa, double ref_seconds) {
  const Pool2dParams p = dronet_maxpool();
  const auto in = random_bytes(static_cast<std::size_t>(p.in_h) * p.in_w * p.c);
  std::vector<uint8_t> out(static_cast<std::size_t>(p.out_h) * p.out_w * p.c);
  for (auto _ : state) {
    for (int c = 0; c < cores; ++c)
      maxpool_ho(KernelCtx{c, cores, {}, isa}, p, in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["out elem/s"] = benchmark::Counter(
      static_cast<double>(out.size()) * state.iterations(), benchmark::Counter::kIsRate);
  set_ratio(state, ref_seconds);
}

void bench_add(benchmark::State& state, int cores, Isa isa, double ref_seconds) {
  const AddParams p = dronet_add();
  const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
  const auto a = random_bytes(n), b = random_bytes(n);
  std::vector<uint8_t> out(n);
  for (auto _ : state) {
    for (int c = 0; c < cores; ++c)
      add_howo(KernelCtx{c, cores, {}, isa}, p, a.data(), b.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["elem/s"] =
      benchmark::Counter(static_cast<double>(n) * state.iterations(), benchmark::Counter::kIsRate);
  set_ratio(state, ref_seconds);
}

void register_pool_and_add() {
  const Pool2dParams mp = dronet_maxpool();
  const auto mp_in = random_bytes(static_cast<std::size_t>(mp.in_h) * mp.in_w * mp.c);
  std::vector<uint8_t> mp_out(static_cast<std::size_t>(mp.out_h) * mp.out_w * mp.c);
  const double maxpool_ref_s = best_seconds([&] { maxpool_ref(mp, mp_in.data(), mp_out.data()); });
  const AddParams ap = dronet_add();
  const std::size_t n = static_cast<std::size_t>(ap.pixels) * ap.c;
  const auto a = random_bytes(n), b = random_bytes(n);
  std::vector<uint8_t> out(n);
  const double add_ref_s = best_seconds([&] { add_ref(ap, a.data(), b.data(), out.data()); });
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (int cores : {1, 8}) {
      const std::string suffix =
          std::string("/") + isa_name(isa) + "/cores:" + std::to_string(cores);
      benchmark::RegisterBenchmark(("maxpool_ho_100x100x32" + suffix).c_str(), bench_maxpool, cores,
                                   isa, maxpool_ref_s);
      benchmark::RegisterBenchmark(("add_howo_25x25x32" + suffix).c_str(), bench_add, cores, isa,
                                   add_ref_s);
    }
  }
}

// Registered before main() runs (the convolution benchmarks register in main).
const bool kRegistered = (register_pool_and_add(), true);

void BM_maxpool_ref(benchmark::State& state) {
  const Pool2dParams p = dronet_maxpool();
  const auto in = random_bytes(static_cast<std::size_t>(p.in_h) * p.in_w * p.c);
  std::vector<uint8_t> out(static_cast<std::size_t>(p.out_h) * p.out_w * p.c);
  for (auto _ : state) {
    maxpool_ref(p, in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_maxpool_ref);

void BM_add_ref(benchmark::State& state) {
  const AddParams p = dronet_add();
  const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
  const auto a = random_bytes(n), b = random_bytes(n);
  std::vector<uint8_t> out(n);
  for (auto _ : state) {
    add_ref(p, a.data(), b.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_add_ref);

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
