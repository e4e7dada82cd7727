// Test harness: runs the per-core shares of a kernel the three ways the
// emulated cluster may schedule them, each core with its own scratch slice
// surrounded by guard bytes that must stay intact.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "host_pool.h"
#include "wren/kernels/types.h"

namespace wren::kernels::testing {

enum class HostThreads { one, two, one_per_core };

inline const char* host_threads_name(HostThreads h) {
  return h == HostThreads::one   ? "1 host thread"
         : h == HostThreads::two ? "2 host threads"
                                 : "1 thread per core";
}

inline constexpr HostThreads kAllHostThreads[] = {HostThreads::one, HostThreads::two,
                                                  HostThreads::one_per_core};

inline constexpr std::size_t kGuardBytes = 64;
inline constexpr std::byte kGuardByte{0xA5};

using CoreKernel = std::function<void(const KernelCtx&)>;

// The pool every test of this binary shares: 8 threads, one per emulated core.
inline HostPool& host_pool() {
  static HostPool pool(8);
  return pool;
}

// The SIMD levels this CPU runs, lowest first (portable always).
inline std::vector<Isa> supported_isas() {
  std::vector<Isa> v;
  for (Isa isa : kAllIsas) {
    if (isa_supported(isa)) v.push_back(isa);
  }
  return v;
}

// Runs cores 0..cores-1 of `kernel` at SIMD level `isa` (empty: the best);
// returns the number of corrupted guard bytes around the cores' scratch
// slices (0 when every core stayed inside).
inline std::size_t run_cores(HostThreads host, int cores, std::size_t scratch_bytes,
                             const CoreKernel& kernel, std::optional<Isa> isa = std::nullopt) {
  const std::size_t stride = scratch_bytes + 2 * kGuardBytes;
  std::vector<std::byte> arena(stride * cores, kGuardByte);
  auto run_core = [&](int core) {
    std::span<std::byte> slice(arena.data() + core * stride + kGuardBytes, scratch_bytes);
    kernel(KernelCtx{core, cores, slice, isa});
  };
  if (host == HostThreads::one) {
    for (int c = 0; c < cores; ++c) run_core(c);
  } else {
    const int threads = host == HostThreads::two ? 2 : cores;
    host_pool().run(threads, [&](int t) {
      for (int c = t; c < cores; c += threads) run_core(c);
    });
  }
  std::size_t corrupted = 0;
  for (int c = 0; c < cores; ++c) {
    const std::byte* base = arena.data() + c * stride;
    for (std::size_t i = 0; i < kGuardBytes; ++i) {
      corrupted += base[i] != kGuardByte;
      corrupted += base[kGuardBytes + scratch_bytes + i] != kGuardByte;
    }
  }
  return corrupted;
}

inline int uniform(std::mt19937& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}
inline int64_t uniform64(std::mt19937& rng, int64_t lo, int64_t hi) {
  return std::uniform_int_distribution<int64_t>(lo, hi)(rng);
}
inline bool chance(std::mt19937& rng, double p) {
  return std::bernoulli_distribution(p)(rng);
}

// Random bytes valid for an 8-bit DType (every byte pattern is).
inline std::vector<uint8_t> random_bytes(std::mt19937& rng, std::size_t n) {
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>(rng());
  return v;
}

inline std::vector<int8_t> random_weights(std::mt19937& rng, std::size_t n) {
  std::vector<int8_t> v(n);
  for (auto& b : v) b = static_cast<int8_t>(rng());
  return v;
}

}  // namespace wren::kernels::testing
