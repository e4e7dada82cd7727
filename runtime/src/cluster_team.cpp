#include "wren/runtime/cluster_team.h"

#include <algorithm>
#include <utility>

#include "wren/base/error.h"
#include "wren/kernels/parallel_split.h"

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
                        : 0),
      limit_threads_(host_threads_ < num_cores_) {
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
  for (int core = 0; core < num_cores_; ++core) {
    CoreSlot& slot = slots_[static_cast<size_t>(core)];
    {
      std::lock_guard lock(slot.mutex);
      slot.stopping = true;
    }
    slot.cv.notify_one();
  }
  for (auto& thread : threads_) thread.join();
}

uint64_t ClusterTeam::fork_count() const {
  return forks_.load();
}

int ClusterTeam::core_of_this_thread() const {
  const auto self = std::this_thread::get_id();
  for (size_t core = 0; core < threads_.size(); ++core) {
    if (threads_[core].get_id() == self) return static_cast<int>(core);
  }
  return -1;
}

void ClusterTeam::start_fork(const CoreFunction& fn, int cores_to_wake, bool independent) {
  // No core runs now: the previous fork joined. Everything written here is
  // published to each core by its slot mutex.
  job_ = &fn;
  independent_ = independent;
  errors_.fill(nullptr);
  arrived_.store(0);
  remaining_.store(cores_to_wake);
  for (int core = 0; core < cores_to_wake; ++core) {
    CoreSlot& slot = slots_[static_cast<size_t>(core)];
    {
      std::lock_guard lock(slot.mutex);
      slot.aborted = false;
      ++slot.fork_generation;
    }
    slot.cv.notify_one();
  }
}

void ClusterTeam::join_fork() {
  {
    std::unique_lock lock(join_mutex_);
    join_cv_.wait(lock, [this] { return remaining_.load() == 0; });
  }
  job_ = nullptr;
  forks_.fetch_add(1);
  for (const auto& error : errors_) {
    if (error) std::rethrow_exception(error);
  }
}

void ClusterTeam::check_not_nested(const char* what) const {
  if (core_of_this_thread() >= 0 || forking_thread_.load() == std::this_thread::get_id()) {
    fail(ErrorCode::internal, "cluster: {}() called from a forked function", what);
  }
}

void ClusterTeam::fork(CoreFunction fn) {
  check_not_nested("fork");
  std::lock_guard serial(caller_mutex_);
  start_fork(fn, num_cores_, false);
  join_fork();
}

void ClusterTeam::fork_independent(CoreFunction fn) {
  check_not_nested("fork_independent");
  std::lock_guard serial(caller_mutex_);
  // This thread runs the first block of cores, so it counts as forked.
  struct Owner {
    std::atomic<std::thread::id>& id;
    explicit Owner(std::atomic<std::thread::id>& i) : id(i) {
      id.store(std::this_thread::get_id());
    }
    ~Owner() { id.store(std::thread::id{}); }
  } owner(forking_thread_);
  // Runner 0 is this thread; the threads of cores 0.. run blocks 1..
  const int runners = host_threads_;
  start_fork(fn, runners - 1, true);
  run_block(0, runners);
  join_fork();
}

void ClusterTeam::run_block(int runner, int runners) {
  const kernels::Range block = kernels::split_range(num_cores_, runner, runners);
  for (int core = block.begin; core < block.end; ++core) {
    try {
      (*job_)(core);
    } catch (...) {
      errors_[static_cast<size_t>(core)] = std::current_exception();
    }
  }
}

void ClusterTeam::core_main(int core_id) {
  CoreSlot& slot = slots_[static_cast<size_t>(core_id)];
  uint64_t seen_generation = 0;
  for (;;) {
    {
      std::unique_lock lock(slot.mutex);
      slot.cv.wait(lock, [&] { return slot.stopping || slot.fork_generation != seen_generation; });
      if (slot.stopping) return;
      seen_generation = slot.fork_generation;
      slot.independent = independent_;
    }
    if (slot.independent) {
      // Cores 1..runners-1 woke as runners; runner 0 is the caller.
      run_block(core_id + 1, host_threads_);
    } else {
      std::exception_ptr error;
      acquire_permit();
      try {
        (*job_)(core_id);
      } catch (const BarrierAborted&) {
        // Another core failed; its exception is the one reported.
      } catch (...) {
        error = std::current_exception();
        abort_barriers();
      }
      release_permit();
      // Moved, not copied: this thread must drop its reference before fork()
      // can return (libstdc++ counts exception_ptr references invisibly to TSan).
      errors_[static_cast<size_t>(core_id)] = std::move(error);
    }
    // The release of this decrement (a read-modify-write chain ending in the
    // last core's) publishes errors_ to fork(), which reads remaining_ == 0.
    if (remaining_.fetch_sub(1) == 1) {
      { std::lock_guard lock(join_mutex_); }  // fork() is waiting or will see 0
      join_cv_.notify_one();
    }
  }
}

void ClusterTeam::acquire_permit() {
  if (!limit_threads_) return;
  std::unique_lock lock(permit_mutex_);
  permit_cv_.wait(lock, [this] { return permits_ > 0; });
  --permits_;
}

void ClusterTeam::release_permit() {
  if (!limit_threads_) return;
  {
    std::lock_guard lock(permit_mutex_);
    ++permits_;
  }
  permit_cv_.notify_one();
}

void ClusterTeam::abort_barriers() {
  for (int core = 0; core < num_cores_; ++core) {
    CoreSlot& slot = slots_[static_cast<size_t>(core)];
    {
      std::lock_guard lock(slot.mutex);
      slot.aborted = true;
    }
    slot.cv.notify_one();
  }
}

void ClusterTeam::barrier() {
  const int core_id = core_of_this_thread();
  if (core_id < 0 || slots_[static_cast<size_t>(core_id)].independent) {
    fail(ErrorCode::internal,
         "cluster: barrier() called outside a fork() (or in fork_independent())");
  }
  CoreSlot& own = slots_[static_cast<size_t>(core_id)];
  uint64_t generation = 0;
  {
    std::lock_guard lock(own.mutex);
    if (own.aborted) throw BarrierAborted{};
    // Safe to read before arriving: it only moves once every core arrived.
    generation = own.barrier_generation;
  }
  if (arrived_.fetch_add(1) + 1 == num_cores_) {
    // The last core to arrive releases the others and keeps its permit. The
    // others are all waiting (or about to), so the count can restart now.
    arrived_.store(0);
    for (int core = 0; core < num_cores_; ++core) {
      CoreSlot& slot = slots_[static_cast<size_t>(core)];
      {
        std::lock_guard lock(slot.mutex);
        ++slot.barrier_generation;
      }
      if (core != core_id) slot.cv.notify_one();
    }
    return;
  }
  release_permit();
  bool completed = false;
  {
    std::unique_lock lock(own.mutex);
    own.cv.wait(lock, [&] { return own.barrier_generation != generation || own.aborted; });
    completed = own.barrier_generation != generation;
  }
  acquire_permit();
  if (!completed) throw BarrierAborted{};
}

}  // namespace wren::runtime
