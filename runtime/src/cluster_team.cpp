#include "wren/runtime/cluster_team.h"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <utility>

#include "wren/base/error.h"
#include "wren/kernels/parallel_split.h"

namespace wren::runtime {
namespace {

// Thrown out of barrier() on cores whose fork was aborted by another core's
// exception; never leaves the team.
struct BarrierAborted {};

int hardware_threads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

int effective_host_threads(int num_cores, int host_threads) {
  if (host_threads == 0) return std::clamp(hardware_threads(), 1, num_cores);
  return std::min(host_threads, num_cores);
}

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

int current_cpu() {
  return sched_getcpu();  // -1 if unknown
}

// Polls `ready` for up to kSpinMicros; true if it came true. After the
// first microsecond it yields between polls when the thread it waits for
// last ran on this CPU (`other_cpu`; unknown or none given: always), so that
// one runs (a wake-up often lands there). On another CPU it does not: on a
// host shared with other jobs, a yield hands the CPU to one of them for a
// whole time slice and the next fork finds no runner.
template <typename Ready>
bool spin_until(Ready& ready, const std::atomic<int>* other_cpu) {
  const auto start = std::chrono::steady_clock::now();
  const auto yield_from = start + std::chrono::microseconds(1);
  const auto deadline = start + std::chrono::microseconds(ClusterTeam::kSpinMicros);
  for (;;) {
    for (int i = 0; i < 32; ++i) {
      if (ready()) return true;
      cpu_relax();
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return ready();
    if (now < yield_from) continue;
    const int other = other_cpu ? other_cpu->load(std::memory_order_relaxed) : -1;
    if (other < 0 || other == current_cpu()) std::this_thread::yield();
  }
}

}  // namespace

ClusterTeam::ClusterTeam(int num_cores, int host_threads)
    : num_cores_(num_cores),
      host_threads_(num_cores >= 1 && num_cores <= kMaxCores && host_threads >= 0
                        ? effective_host_threads(num_cores, host_threads)
                        : 0),
      limit_threads_(host_threads_ < num_cores_),
      spin_(host_threads_ <= hardware_threads()),
      spin_full_(num_cores_ <= hardware_threads()) {
  if (num_cores < 1 || num_cores > kMaxCores) {
    fail(ErrorCode::invalid_config, "cluster: {} cores requested, expected 1..{}", num_cores,
         kMaxCores);
  }
  if (host_threads < 0) {
    fail(ErrorCode::invalid_config, "cluster: {} host threads requested, expected >= 1 (0 = auto)",
         host_threads);
  }
  permits_ = host_threads_;
  start_threads(host_threads_ - 1);  // the fork_independent() runners
}

void ClusterTeam::start_threads(int count) {
  // Only the forking thread (caller_mutex_ or the constructor) writes; a
  // reader looks at the first started_ threads only (core_of_this_thread).
  for (int core = started_.load(); core < count; ++core) {
    threads_[static_cast<size_t>(core)] = std::thread([this, core] { core_main(core); });
    started_.store(core + 1);
  }
}

ClusterTeam::~ClusterTeam() {
  const int started = started_.load();
  for (int core = 0; core < started; ++core) {
    CoreSlot& slot = slots_[static_cast<size_t>(core)];
    {
      std::lock_guard lock(slot.mutex);
      slot.stopping.store(true);
    }
    slot.cv.notify_one();
  }
  for (int core = 0; core < started; ++core) threads_[static_cast<size_t>(core)].join();
}

uint64_t ClusterTeam::fork_count() const {
  return forks_.load();
}

int ClusterTeam::core_of_this_thread() const {
  const auto self = std::this_thread::get_id();
  const auto started = static_cast<size_t>(started_.load());
  for (size_t core = 0; core < started; ++core) {
    if (threads_[core].get_id() == self) return static_cast<int>(core);
  }
  return -1;
}

// The waker changes the state `ready` reads (seq_cst), then reads
// `sleeping` (seq_cst); the waiter sets `sleeping` under the mutex, then
// reads the state: one of the two sees the other, so a wake-up is never lost
// and a waiter that is only polling costs the waker no system call.
template <typename Ready>
void ClusterTeam::wait_on(CoreSlot& slot, bool spin, Ready&& ready,
                          const std::atomic<int>* other_cpu) {
  if (spin && spin_until(ready, other_cpu)) return;
  std::unique_lock lock(slot.mutex);
  slot.sleeping.store(true);
  slot.cv.wait(lock, ready);
  slot.sleeping.store(false);
}

void ClusterTeam::wake(CoreSlot& slot) {
  if (!slot.sleeping.load()) return;
  { std::lock_guard lock(slot.mutex); }  // the waiter is inside cv.wait now
  slot.cv.notify_one();
}

void ClusterTeam::start_fork(const CoreFunction& fn) {
  // No core runs now: the previous fork joined. Everything written here is
  // published to each core by its fork_generation (or its slot mutex).
  job_ = &fn;
  errors_.fill(nullptr);
  arrived_.store(0);
  remaining_.store(num_cores_);
  for (int core = 0; core < num_cores_; ++core) {
    CoreSlot& slot = slots_[static_cast<size_t>(core)];
    {
      std::lock_guard lock(slot.mutex);  // barrier() reads aborted under it
      slot.aborted = false;
    }
    slot.fork_generation.fetch_add(1);
    wake(slot);
  }
}

void ClusterTeam::join_fork() {
  wait_on(joiner_, spin_full_, [this] { return remaining_.load() == 0; });
  finish_fork();
}

void ClusterTeam::finish_fork() {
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
  start_threads(num_cores_);
  start_fork(fn);
  join_fork();
}

void ClusterTeam::fork_independent(CoreFunction fn) {
  fork_independent(fn, host_threads_);
}

void ClusterTeam::fork_independent(CoreFunction fn, int max_host_threads) {
  check_not_nested("fork_independent");
  std::lock_guard serial(caller_mutex_);
  // This thread runs cores too, so it counts as forked.
  struct Owner {
    std::atomic<std::thread::id>& id;
    explicit Owner(std::atomic<std::thread::id>& i) : id(i) {
      id.store(std::this_thread::get_id());
    }
    ~Owner() { id.store(std::thread::id{}); }
  } owner(forking_thread_);
  job_ = &fn;
  errors_.fill(nullptr);
  num_blocks_ = std::clamp(max_host_threads, 1, host_threads_);
  if (serial_forks_left_ > 0) {
    --serial_forks_left_;
    num_blocks_ = 1;
  }
  for (int b = 0; b < num_blocks_; ++b) {
    const kernels::Range r = kernels::split_range(num_cores_, b, num_blocks_);
    // Core 0 is this thread's: claimed before any runner can look.
    const int begin = b == 0 ? r.begin + 1 : r.begin;
    blocks_[static_cast<size_t>(b)].ids.store(static_cast<uint32_t>(begin) << 16 |
                                              static_cast<uint32_t>(r.end));
  }
  const int runners = num_blocks_ - 1;
  if (runners > 0) caller_cpu_.store(current_cpu(), std::memory_order_relaxed);
  for (int r = 0; r < runners; ++r) {
    CoreSlot& slot = slots_[static_cast<size_t>(r)];
    slot.offer.store(kOffered);  // publishes job_, errors_ and the blocks
    wake(slot);
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = runners > 0 ? Clock::now() : Clock::time_point{};
  run_core(0);
  run_blocks(0);
  // Withdraw the offers nobody took; wait for the runners that took one.
  Clock::time_point idle{};
  for (int r = 0; r < runners; ++r) {
    CoreSlot& slot = slots_[static_cast<size_t>(r)];
    int offered = kOffered;
    if (slot.offer.compare_exchange_strong(offered, kNoOffer)) {
      // The runner did not get to it during the whole fork: after a few in
      // a row, it is not getting a CPU (or sleeps for good reason).
      if (++withdrawn_in_a_row_ >= kWithdrawnOffersForSerial) {
        withdrawn_in_a_row_ = 0;
        serial_forks_left_ = kSerialForksAfterStall;
      }
      continue;
    }
    withdrawn_in_a_row_ = 0;
    if (idle == Clock::time_point{}) idle = Clock::now();
    wait_on(
        joiner_, spin_, [&] { return slot.offer.load() == kNoOffer; }, &slot.cpu);
  }
  if (idle != Clock::time_point{}) {
    // Waiting longer than this thread worked (and than a wake-up takes)
    // means a runner was descheduled holding a core id: the host is
    // oversubscribed, so the next forks run here alone, then it tries again.
    const Clock::time_point end = Clock::now();
    if (end - idle >
        std::max<Clock::duration>(idle - start, std::chrono::microseconds(kSpinMicros)))
      serial_forks_left_ = kSerialForksAfterStall;
  }
  finish_fork();
}

int ClusterTeam::claim(int block, bool front) {
  std::atomic<uint32_t>& ids = blocks_[static_cast<size_t>(block)].ids;
  uint32_t v = ids.load();
  for (;;) {
    const uint32_t begin = v >> 16, end = v & 0xFFFF;
    if (begin >= end) return -1;
    const uint32_t next = front ? (begin + 1) << 16 | end : begin << 16 | (end - 1);
    if (ids.compare_exchange_weak(v, next)) return static_cast<int>(front ? begin : end - 1);
  }
}

void ClusterTeam::run_core(int core) {
  try {
    (*job_)(core);
  } catch (...) {
    errors_[static_cast<size_t>(core)] = std::current_exception();
  }
}

void ClusterTeam::run_blocks(int own_block) {
  for (int core = claim(own_block, true); core >= 0; core = claim(own_block, true)) run_core(core);
  for (int i = 1; i < num_blocks_; ++i) {
    const int other = (own_block + i) % num_blocks_;
    for (int core = claim(other, false); core >= 0; core = claim(other, false)) run_core(core);
  }
}

void ClusterTeam::core_main(int core_id) {
  CoreSlot& slot = slots_[static_cast<size_t>(core_id)];
  // Only fork_independent() runners poll: the others wake for fork() alone.
  const bool spin = spin_ && core_id < host_threads_ - 1;
  uint64_t seen_generation = 0;
  bool late = false;  // the last offer was withdrawn before this thread got to it
  for (;;) {
    // A runner too late for the last offer does not poll: it would only take
    // CPU time from the caller.
    wait_on(
        slot, spin && !late,
        [&] {
          return slot.offer.load() == kOffered || slot.fork_generation.load() != seen_generation ||
                 slot.stopping.load();
        },
        &caller_cpu_);
    if (slot.stopping.load()) return;
    int offered = kOffered;
    if (slot.offer.compare_exchange_strong(offered, kTaken)) {
      late = false;
      slot.cpu.store(current_cpu(), std::memory_order_relaxed);
      slot.independent = true;
      run_blocks(core_id + 1);
      slot.independent = false;
      // seq_cst, then wake() reads `sleeping`: see wait_on().
      slot.offer.store(kNoOffer);
      wake(joiner_);
      continue;
    }
    const uint64_t generation = slot.fork_generation.load();
    if (generation == seen_generation) {  // the offer was withdrawn
      late = true;
      continue;
    }
    seen_generation = generation;
    run_full_fork_core(core_id);
  }
}

void ClusterTeam::run_full_fork_core(int core_id) {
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
  // The release of this decrement (a read-modify-write chain ending in the
  // last core's) publishes errors_ to fork(), which reads remaining_ == 0.
  if (remaining_.fetch_sub(1) == 1) wake(joiner_);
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
