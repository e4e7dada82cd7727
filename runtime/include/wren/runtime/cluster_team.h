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
//   every fork: the host_threads - 1 runners of fork_independent() at
//   construction, the others at the first fork() (a team that only runs
//   fork_independent(), as fast mode's 8 shares on 2 threads, has 1 thread
//   besides the caller). `host_threads` (1..N, clamped to N) bounds how many cores
//   execute at the same time: a core holds one of `host_threads` permits
//   while it runs and gives it back while it waits in barrier(), so barriers
//   work for any host_threads. Results must not depend on it; only speed does.
// - Waiting blocks on mutexes and condition variables. The one exception is
//   short: when the threads of fork_independent() fit the host's hardware
//   threads, its runner threads and the caller poll for up to kSpinMicros
//   before blocking (waiting for the next fork, waiting for the join), because
//   a futex wake-up costs 10-50 us on a small VM and kernels on one tile are
//   ~10-100 us apart; oversubscribed teams (more threads than hardware
//   threads) never poll, so a poller cannot starve the thread it waits for.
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
  // The longest a thread polls before it blocks (see the contract).
  static constexpr int kSpinMicros = 50;
  // fork_independent() calls that stay on the caller after a stalled join
  // or kWithdrawnOffersForSerial withdrawn offers in a row.
  static constexpr int kSerialForksAfterStall = 64;
  static constexpr int kWithdrawnOffersForSerial = 3;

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
  // core id, but on at most host_threads host threads. The core ids are cut
  // into host_threads blocks of consecutive ids (split_range): the calling
  // thread runs the first block from core 0 up, runner thread r block r + 1;
  // whoever finishes its block takes the remaining ids of the others from
  // their ends, and an offer no runner has taken when the caller has run out
  // of ids is withdrawn, so a runner that the host has not scheduled yet
  // never delays the join (a 2-vCPU VM shared with builds does that often),
  // and neighbouring cores mostly share a host thread. With 1 host thread
  // nothing is woken. When the host is oversubscribed (the caller had to
  // wait for a runner longer than it worked itself and than kSpinMicros, or
  // kWithdrawnOffersForSerial offers in a row were not taken), the next
  // kSerialForksAfterStall calls run on the caller alone: a polling runner
  // that gets no CPU in time only takes CPU from the caller. fn must not
  // call barrier() (ErrorCode::internal). Exceptions and fork_count() as for
  // fork().
  void fork_independent(CoreFunction fn);
  // The same on at most max_host_threads (>= 1, capped at host_threads)
  // host threads: for work too small to repay waking a thread.
  void fork_independent(CoreFunction fn, int max_host_threads);

 private:
  // What one core waits on: its own mutex and condition variable, so that a
  // fork or a barrier release wakes each core without all of them fighting
  // over one mutex (on 2 host cores that herd doubled the fork latency).
  // CoreSlot::offer: none; offered by the caller; taken by the runner.
  static constexpr int kNoOffer = 0, kOffered = 1, kTaken = 2;
  struct alignas(64) CoreSlot {
    std::mutex mutex;
    std::condition_variable cv;
    std::atomic<uint64_t> fork_generation{0};  // bumped by fork()
    std::atomic<int> offer{kNoOffer};          // fork_independent() work for this runner
    std::atomic<bool> sleeping{false};         // in cv.wait: a waker must notify
    std::atomic<bool> stopping{false};
    std::atomic<int> cpu{-1};         // where the runner took its last offer (a poll hint)
    uint64_t barrier_generation = 0;  // bumped when a barrier completes (mutex)
    bool aborted = false;             // a core of the current fork threw (mutex)
    bool independent = false;         // running fork_independent() work (own thread only)
  };
  void start_threads(int count);  // cores [started_, count), if not running yet
  void core_main(int core_id);
  void start_fork(const CoreFunction& fn);
  void join_fork();
  void finish_fork();
  // Blocks (after polling if `spin`) until `ready` holds; `slot` gives the
  // mutex, condition variable and sleeping flag a waker checks; `other_cpu`,
  // where the thread it waits for last ran (polls yield only on that CPU).
  template <typename Ready>
  void wait_on(CoreSlot& slot, bool spin, Ready&& ready,
               const std::atomic<int>* other_cpu = nullptr);
  static void wake(CoreSlot& slot);
  // A core id of fork_independent() block `block`, from its front or its
  // back, or -1 when the block is used up.
  int claim(int block, bool front);
  void run_core(int core);
  void run_blocks(int own_block);
  void run_full_fork_core(int core_id);
  int core_of_this_thread() const;  // -1 outside the team
  void check_not_nested(const char* what) const;
  void acquire_permit();
  void release_permit();
  void abort_barriers();

  const int num_cores_;
  const int host_threads_;
  const bool limit_threads_;  // host_threads_ < num_cores_: permits in use
  const bool spin_;           // host_threads_ fit the hardware threads: poll before blocking
  const bool spin_full_;      // num_cores_ fit them too: fork() may poll at the join

  std::mutex caller_mutex_;                        // serialises fork() callers
  std::atomic<std::thread::id> forking_thread_{};  // runs core 0 in fork_independent()
  const CoreFunction* job_ = nullptr;
  std::atomic<uint64_t> forks_{0};
  std::array<std::exception_ptr, kMaxCores> errors_{};  // slot per core, read after join

  std::atomic<int> remaining_{0};  // fork(): cores still running
  // fork_independent(): the unclaimed ids [begin, end) of every block,
  // packed as begin << 16 | end, and the number of blocks.
  struct alignas(64) Block {
    std::atomic<uint32_t> ids{0};
  };
  std::array<Block, kMaxCores> blocks_{};
  int num_blocks_ = 0;
  int serial_forks_left_ = 0;        // caller_mutex_: see kSerialForksAfterStall
  int withdrawn_in_a_row_ = 0;       // caller_mutex_
  std::atomic<int> caller_cpu_{-1};  // where fork_independent() last ran (a poll hint)
  CoreSlot joiner_;                  // the caller waiting for a join (mutex, cv, sleeping)

  std::atomic<int> arrived_{0};  // cores waiting in the current barrier

  std::mutex permit_mutex_;
  std::condition_variable permit_cv_;
  int permits_ = 0;

  std::array<CoreSlot, kMaxCores> slots_;
  std::array<std::thread, kMaxCores> threads_;  // the first started_ are running
  std::atomic<int> started_{0};
};

}  // namespace wren::runtime
