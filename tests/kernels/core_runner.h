// Test harness: runs the per-core shares of a kernel the three ways the
// emulated cluster may schedule them, each core with its own scratch slice
// surrounded by guard bytes that must stay intact.
#pragma once

#include <cstddef>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "wren/kernels/types.h"

namespace wren::kernels::testing {

enum class HostThreads { one, two, one_per_core };

inline const char* host_threads_name(HostThreads h) {
  return h == HostThreads::one ? "1 host thread" : h == HostThreads::two ? "2 host threads" : "1 thread per core";
}

inline constexpr HostThreads kAllHostThreads[] = {HostThreads::one, HostThreads::two, HostThreads::one_per_core};

inline constexpr std::size_t kGuardBytes = 64;
inline constexpr std::byte kGuardByte{0xA5};

using CoreKernel = std::function<void(const KernelCtx&)>;

// A fixed set of host threads reused across runs (creating threads for every
// one of thousands of kernel runs would dominate the suite's time). run()
// blocks until every thread has finished its part.
class HostPool {
 public:
  explicit HostPool(int threads) {
    for (int t = 0; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
  }
  ~HostPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  HostPool(const HostPool&) = delete;
  HostPool& operator=(const HostPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()); }

  // Calls job(t) on the first `threads` workers, t = 0..threads-1.
  void run(int threads, const std::function<void(int)>& job) {
    std::unique_lock lock(mutex_);
    job_ = &job;
    active_ = threads;
    pending_ = threads;
    ++generation_;
    wake_.notify_all();
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
  }

 private:
  void work(int t) {
    uint64_t seen = 0;
    std::unique_lock lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (t >= active_) continue;
      const std::function<void(int)>* job = job_;
      lock.unlock();
      (*job)(t);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(int)>* job_ = nullptr;
  uint64_t generation_ = 0;
  int active_ = 0, pending_ = 0;
  bool stop_ = false;
};

// The pool every test of this binary shares: 8 threads, one per emulated core.
inline HostPool& host_pool() {
  static HostPool pool(8);
  return pool;
}

// Runs cores 0..cores-1 of `kernel`; returns the number of corrupted guard
// bytes around the cores' scratch slices (0 when every core stayed inside).
inline std::size_t run_cores(HostThreads host, int cores, std::size_t scratch_bytes, const CoreKernel& kernel) {
  const std::size_t stride = scratch_bytes + 2 * kGuardBytes;
  std::vector<std::byte> arena(stride * cores, kGuardByte);
  auto run_core = [&](int core) {
    std::span<std::byte> slice(arena.data() + core * stride + kGuardBytes, scratch_bytes);
    kernel(KernelCtx{core, cores, slice});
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

inline int uniform(std::mt19937& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
inline int64_t uniform64(std::mt19937& rng, int64_t lo, int64_t hi) {
  return std::uniform_int_distribution<int64_t>(lo, hi)(rng);
}
inline bool chance(std::mt19937& rng, double p) { return std::bernoulli_distribution(p)(rng); }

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
