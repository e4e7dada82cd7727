// Convolution throughput on the PULP-Dronet layer shapes, in MAC/s, for the
// reference, each cluster variant at every SIMD level and several core
// counts, and the host convolution of `fast` mode at every level; the
// counter x_ref is the speed-up over conv2d_ref on the same layer (the
// reference is timed once per layer at start-up). "threads"
// runs every core's share on its own thread of a persistent host team (the
// host has fewer cores than the cluster, so this shows the split's overhead
// and balance, not GAP8 speed); "serial" runs all shares one after the other
// on one thread.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "host_pool.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/host/conv2d_host.h"
#include "wren/kernels/kernel_id.h"
#include "wren/kernels/select.h"

namespace wren::kernels {
namespace {

struct Layer {
  const char* name;
  Conv2dParams p;
};

Conv2dParams conv(int in_hw, int in_c, int out_c, int k, int stride, int pad) {
  Conv2dParams p;
  p.in_h = p.in_w = in_hw;
  p.in_c = in_c, p.out_c = out_c;
  p.k_h = p.k_w = k;
  p.stride_h = p.stride_w = stride;
  p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = pad;
  p.out_h = p.out_w = (in_hw + 2 * pad - k) / stride + 1;
  p.in_type = DType::u8;
  p.out_type = DType::u8;
  return p;
}

std::vector<Layer> dronet_layers() {
  return {
      {"conv1_5x5s2_200x200x1", conv(200, 1, 32, 5, 2, 2)},
      {"rb1_conv1_3x3s2_50x50x32", conv(50, 32, 32, 3, 2, 1)},
      {"rb1_conv2_3x3_25x25x32", conv(25, 32, 32, 3, 1, 1)},
      {"rb1_bypass_1x1s2_50x50x32", conv(50, 32, 32, 1, 2, 0)},
      {"rb2_conv1_3x3s2_25x25x32", conv(25, 32, 64, 3, 2, 1)},
      {"rb2_conv2_3x3_13x13x64", conv(13, 64, 64, 3, 1, 1)},
      {"rb2_bypass_1x1s2_25x25x32", conv(25, 32, 64, 1, 2, 0)},
      {"rb3_conv1_3x3s2_13x13x64", conv(13, 64, 128, 3, 2, 1)},
      {"rb3_conv2_3x3_7x7x128", conv(7, 128, 128, 3, 1, 1)},
      {"rb3_bypass_1x1s2_13x13x64", conv(13, 64, 128, 1, 2, 0)},
  };
}

struct Buffers {
  std::vector<uint8_t> in;
  std::vector<int8_t> w;
  std::vector<int64_t> mul, add;
  std::vector<uint8_t> out;
  Requant rq;

  explicit Buffers(const Conv2dParams& p) {
    std::mt19937 rng(1);
    in.resize(static_cast<std::size_t>(p.in_h) * p.in_w * p.in_c);
    w.resize(static_cast<std::size_t>(p.out_c) * p.k_h * p.k_w * p.in_c_per_group());
    for (auto& v : in) v = static_cast<uint8_t>(rng());
    for (auto& v : w) v = static_cast<int8_t>(rng());
    rq = Requant::from_quantlab(std::vector<int64_t>(p.out_c, 181),
                                std::vector<int64_t>(p.out_c, 1 << 15), 16, 0, 255);
    out.resize(static_cast<std::size_t>(p.out_h) * p.out_w * p.out_c);
  }
  Conv2dData data() { return {in.data(), w.data(), nullptr, rq.view(), out.data()}; }
};

using ConvFn = void (*)(const KernelCtx&, const Conv2dParams&, const Conv2dData&);

// Best of three runs of conv2d_ref, in seconds.
double reference_seconds(const Conv2dParams& p) {
  Buffers b(p);
  double best = 1e9;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    conv2d_ref(p, b.data());
    benchmark::DoNotOptimize(b.out.data());
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// x_ref = reference time / time per iteration (a rate of ref_seconds per iteration).
void set_ratio(benchmark::State& state, double ref_seconds) {
  state.counters["x_ref"] = benchmark::Counter(
      ref_seconds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void set_counters(benchmark::State& state, const Conv2dParams& p) {
  state.counters["MAC/s"] = benchmark::Counter(static_cast<double>(p.macs()) * state.iterations(),
                                               benchmark::Counter::kIsRate);
  state.counters["MMAC"] = static_cast<double>(p.macs()) / 1e6;
}

void bench_reference(benchmark::State& state, Conv2dParams p) {
  Buffers b(p);
  for (auto _ : state) {
    conv2d_ref(p, b.data());
    benchmark::DoNotOptimize(b.out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, p);
}

// fast mode: the packed host convolution on one thread.
void bench_host(benchmark::State& state, Conv2dParams p, Isa isa, double ref_seconds) {
  Buffers b(p);
  const host::PackedConv2d packed = host::pack_conv2d(p, b.w.data(), isa);
  std::vector<std::byte> scratch(host::host_conv2d_scratch_bytes(packed));
  const Conv2dData d = b.data();
  for (auto _ : state) {
    host::host_conv2d(KernelCtx{0, 1, scratch}, packed, d);
    benchmark::DoNotOptimize(b.out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, p);
  set_ratio(state, ref_seconds);
}

void bench_variant(benchmark::State& state, Conv2dParams p, ConvFn fn, int cores, bool threads,
                   Isa isa, double ref_seconds) {
  Buffers b(p);
  const std::size_t scratch_bytes = conv2d_im2col_scratch_bytes(p);
  std::vector<std::vector<std::byte>> scratch(cores, std::vector<std::byte>(scratch_bytes));
  const Conv2dData d = b.data();
  auto run_core = [&](int core) { fn(KernelCtx{core, cores, scratch[core], isa}, p, d); };
  testing::HostPool team(cores);
  const std::function<void(int)> job = run_core;
  for (auto _ : state) {
    if (threads) {
      team.run(cores, job);
    } else {
      for (int c = 0; c < cores; ++c) run_core(c);
    }
    benchmark::DoNotOptimize(b.out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, p);
  set_ratio(state, ref_seconds);
}

struct VariantFn {
  KernelId id;
  ConvFn fn;
};

void register_all() {
  const VariantFn variants[] = {
      {KernelId::conv2d_im2col_ho, conv2d_im2col_ho},
      {KernelId::conv2d_im2col_co, conv2d_im2col_co},
      {KernelId::conv2d_pointwise_howo, conv2d_pointwise_howo},
  };
  for (const Layer& layer : dronet_layers()) {
    const std::string base = layer.name;
    const double ref_seconds = reference_seconds(layer.p);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      const std::string name = base + "/host_conv2d/" + isa_name(isa);
      benchmark::RegisterBenchmark(name.c_str(), bench_host, layer.p, isa, ref_seconds)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    benchmark::RegisterBenchmark((base + "/conv2d_ref").c_str(), bench_reference, layer.p)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    for (const VariantFn& v : variants) {
      if (v.id == KernelId::conv2d_pointwise_howo && !is_pointwise(layer.p)) continue;
      for (Isa isa : kAllIsas) {
        if (!isa_supported(isa)) continue;
        for (int cores : {1, 2, 8}) {
          for (bool threads : {false, true}) {
            if (cores == 1 && threads) continue;
            const std::string name = base + "/" + std::string(kernel_name(v.id)) + "/" +
                                     isa_name(isa) + "/cores:" + std::to_string(cores) +
                                     (threads ? "/threads" : "/serial");
            benchmark::RegisterBenchmark(name.c_str(), bench_variant, layer.p, v.fn, cores, threads,
                                         isa, ref_seconds)
                ->Unit(benchmark::kMillisecond)
                ->UseRealTime();
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace wren::kernels

int main(int argc, char** argv) {
  wren::kernels::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
