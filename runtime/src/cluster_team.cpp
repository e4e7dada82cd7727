#include "wren/runtime/cluster_team.h"

#include <algorithm>

#include "wren/base/error.h"

namespace wren::runtime {
namespace {

// Thrown out of barrier() on cores whose fork was aborted by another core's
// exception; never leaves the team.
struct BarrierAborted {};

int effective_host_threads(int num_cores, int host_threads) {
  if (host_threads == 0) {
    const int hardware = static_cast<int>(std::thread::hardware_concurrency());
    return std::clamp(hardware, 1, num_cores);
  }
  return std::min(host_threads, num_cores);
}

}  // namespace

ClusterTeam::ClusterTeam(int num_cores, int host_threads)
    : num_cores_(num_cores),
      host_threads_(num_cores >= 1 && num_cores <= kMaxCores && host_threads >= 0
                        ? effective_host_threads(num_cores, host_threads)
                        : 0) {
  if (num_cores < 1 || num_cores > kMaxCores) {
    fail(ErrorCode::invalid_config, "cluster: {} cores requested, expected 1..{}", num_cores,
         kMaxCores);
  }
  if (host_threads < 0) {
    fail(ErrorCode::invalid_config, "cluster: {} host threads requested, expected >= 1 (0 = auto)",
         host_threads);
  }
  permits_ = host_threads_;
  threads_.reserve(static_cast<size_t>(num_cores_));
  for (int core = 0; core < num_cores_; ++core) {
    threads_.emplace_back([this, core] { core_main(core); });
  }
}

ClusterTeam::~ClusterTeam() {
  {
    std::lock_guard lock(fork_mutex_);
    stopping_ = true;
  }
  fork_cv_.notify_all();
  for (auto& thread : threads_) thread.join();
}

uint64_t ClusterTeam::fork_count() const {
  std::lock_guard lock(fork_mutex_);
  return generation_;
}

bool ClusterTeam::on_core_thread() const {
  const auto self = std::this_thread::get_id();
  return std::any_of(threads_.begin(), threads_.end(),
                     [&](const std::thread& t) { return t.get_id() == self; });
}

void ClusterTeam::fork(CoreFunction fn) {
  if (on_core_thread()) fail(ErrorCode::internal, "cluster: fork() called from a forked function");
  std::lock_guard serial(caller_mutex_);
  {
    std::lock_guard lock(sync_mutex_);
    aborted_ = false;
    arrived_ = 0;
  }
  std::unique_lock lock(fork_mutex_);
  errors_.fill(nullptr);
  job_ = &fn;
  remaining_ = num_cores_;
  ++generation_;
  fork_cv_.notify_all();
  join_cv_.wait(lock, [this] { return remaining_ == 0; });
  job_ = nullptr;
  for (const auto& error : errors_) {
    if (error) std::rethrow_exception(error);
  }
}

void ClusterTeam::core_main(int core_id) {
  uint64_t seen_generation = 0;
  for (;;) {
    const CoreFunction* job = nullptr;
    {
      std::unique_lock lock(fork_mutex_);
      fork_cv_.wait(lock, [&] { return stopping_ || generation_ != seen_generation; });
      if (stopping_) return;
      seen_generation = generation_;
      job = job_;
    }
    std::exception_ptr error;
    {
      std::unique_lock sync_lock(sync_mutex_);
      acquire_permit(sync_lock);
    }
    try {
      (*job)(core_id);
    } catch (const BarrierAborted&) {
      // Another core failed; its exception is the one reported.
    } catch (...) {
      error = std::current_exception();
      abort_barriers();
    }
    {
      std::lock_guard sync_lock(sync_mutex_);
      release_permit_locked();
    }
    std::lock_guard lock(fork_mutex_);
    errors_[static_cast<size_t>(core_id)] = error;
    if (--remaining_ == 0) join_cv_.notify_one();
  }
}

void ClusterTeam::acquire_permit(std::unique_lock<std::mutex>& sync_lock) {
  permit_cv_.wait(sync_lock, [this] { return permits_ > 0; });
  --permits_;
}

void ClusterTeam::release_permit_locked() {
  ++permits_;
  permit_cv_.notify_one();
}

void ClusterTeam::abort_barriers() {
  {
    std::lock_guard lock(sync_mutex_);
    aborted_ = true;
  }
  barrier_cv_.notify_all();
}

void ClusterTeam::barrier() {
  if (!on_core_thread()) fail(ErrorCode::internal, "cluster: barrier() called outside a fork");
  std::unique_lock lock(sync_mutex_);
  if (aborted_) throw BarrierAborted{};
  if (++arrived_ == num_cores_) {
    // The last core to arrive keeps its permit and goes on.
    arrived_ = 0;
    ++barrier_generation_;
    barrier_cv_.notify_all();
    return;
  }
  const uint64_t generation = barrier_generation_;
  release_permit_locked();
  barrier_cv_.wait(lock, [&] { return barrier_generation_ != generation || aborted_; });
  const bool completed = barrier_generation_ != generation;
  acquire_permit(lock);
  if (!completed) throw BarrierAborted{};
}

}  // namespace wren::runtime
