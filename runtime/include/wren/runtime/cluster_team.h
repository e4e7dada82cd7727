// The emulated GAP8 cluster: a persistent team of N cores (1..8) with
// fork/join and barrier, modelled on pi_cl_team_fork.
//
//   ClusterTeam team(8, 2);          // 8 emulated cores, at most 2 run at once
//   team.fork([&](int core_id) {     // runs once per core id 0..7, then joins
//     produce(core_id);
//     team.barrier();                // all 8 cores meet here
//     consume(core_id);
//   });
//   team.fork_independent(run_kernel_share);  // no barriers: cheaper, see below
//
// Contract:
// - Each emulated core is its own host thread, started once and reused by
//   every fork. `host_threads` (1..N, clamped to N) bounds how many cores
//   execute at the same time: a core holds one of `host_threads` permits
//   while it runs and gives it back while it waits in barrier(), so barriers
//   work for any host_threads. Results must not depend on it; only speed does.
// - All waiting blocks on mutexes and condition variables; nothing spins (the
//   host has 2 cores shared with the DMA thread and with other work).
// - barrier() may only be called from inside a forked function and must be
//   reached by all N cores the same number of times (as on the hardware).
// - An exception thrown by a forked function is captured; cores waiting in a
//   barrier of that fork are released (their barrier() throws an internal
//   abort that the team swallows), and fork() rethrows the exception of the
//   lowest failing core id on the calling thread. The team stays usable.
// - fork() is not reentrant: calling it (or fork_independent()) from a
//   forked function is an ErrorCode::internal error. Concurrent fork() calls
//   from several outside threads are serialised.
// - The destructor joins all core threads; it must not run during a fork().
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "wren/runtime/core_function.h"

namespace wren::runtime {

class ClusterTeam {
 public:
  static constexpr int kMaxCores = 8;

  // num_cores in 1..8; host_threads >= 1 (clamped to num_cores), or 0 for
  // min(num_cores, host hardware threads). Bad values: ErrorCode::invalid_config.
  explicit ClusterTeam(int num_cores = kMaxCores, int host_threads = 0);
  ~ClusterTeam();
  ClusterTeam(const ClusterTeam&) = delete;
  ClusterTeam& operator=(const ClusterTeam&) = delete;

  int num_cores() const { return num_cores_; }
  int host_threads() const { return host_threads_; }
  // Forks completed so far (with or without an exception).
  uint64_t fork_count() const;

  // Runs fn(core_id) once for every core id in [0, num_cores) and returns when
  // all have finished.
  void fork(CoreFunction fn);

  // All num_cores cores of the current fork meet here.
  void barrier();

  // Like fork(), for functions whose cores never meet (every kernel of a
  // tile: each core computes its own share): runs fn(core_id) once for every
  // core id, but on only host_threads host threads, each taking a block of
  // consecutive core ids, the calling thread taking the first. That wakes
  // host_threads - 1 threads instead of num_cores (none with 1 host thread),
  // which on a 2-core host cuts the cost of a fork several times. fn must
  // not call barrier() (ErrorCode::internal). Exceptions and fork_count() as
  // for fork().
  void fork_independent(CoreFunction fn);

 private:
  // What one core waits on: its own mutex and condition variable, so that a
  // fork or a barrier release wakes each core without all of them fighting
  // over one mutex (on 2 host cores that herd doubled the fork latency).
  struct alignas(64) CoreSlot {
    std::mutex mutex;
    std::condition_variable cv;
    uint64_t fork_generation = 0;     // bumped by fork()
    uint64_t barrier_generation = 0;  // bumped when a barrier completes
    bool aborted = false;             // a core of the current fork threw
    bool independent = false;         // running a fork_independent() block
    bool stopping = false;
  };

  void core_main(int core_id);
  void start_fork(const CoreFunction& fn, int cores_to_wake, bool independent);
  void join_fork();
  void run_block(int runner, int runners);
  int core_of_this_thread() const;  // -1 outside the team
  void check_not_nested(const char* what) const;
  void acquire_permit();
  void release_permit();
  void abort_barriers();

  const int num_cores_;
  const int host_threads_;
  const bool limit_threads_;  // host_threads_ < num_cores_: permits in use

  std::mutex caller_mutex_;                        // serialises fork() callers
  std::atomic<std::thread::id> forking_thread_{};  // runs a block in fork_independent()
  const CoreFunction* job_ = nullptr;
  bool independent_ = false;  // the current fork is a fork_independent()
  std::atomic<uint64_t> forks_{0};
  std::array<std::exception_ptr, kMaxCores> errors_{};  // slot per core, read after join

  std::atomic<int> remaining_{0};  // cores still running the current fork
  std::mutex join_mutex_;
  std::condition_variable join_cv_;

  std::atomic<int> arrived_{0};  // cores waiting in the current barrier

  std::mutex permit_mutex_;
  std::condition_variable permit_cv_;
  int permits_ = 0;

  std::array<CoreSlot, kMaxCores> slots_;
  std::vector<std::thread> threads_;
};

}  // namespace wren::runtime
