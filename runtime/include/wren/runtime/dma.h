// The emulated cluster DMA: performs DmaTransfers between the Memories'
// arenas in issue order, with asynchronous completion.
//
//   DmaEngine dma(memories);
//   DmaId next = dma.issue(load_tile(i + 1));  // returns at once, nothing copied yet
//   compute(i);                                 // the copy is outstanding meanwhile
//   dma.wait(next);                             // tile i + 1 is in L1
//
// Contract:
// - issue() only enqueues; it may be called from any thread, including the
//   cluster cores. Ids increase from 1 in issue order; transfers complete in
//   that order (a FIFO, like GAP8's cluster DMA), so wait(id) also means
//   every earlier transfer is done.
// - Who copies: a transfer is performed after issue() has returned, by one
//   performer at a time in FIFO order. The performer is the engine's worker
//   thread once the bytes queued and not yet performed reach
//   DmaOptions::worker_min_bytes (then it drains the queue), else the first
//   thread that waits for it (wait() and wait_all() perform the outstanding
//   transfers up to the id they wait for, unless the worker or another
//   waiter is already at it, in which case they block). Why: on the host a
//   thread hand-off costs ~10 us, a tile's copy well under 1 us, so small
//   transfers are cheapest on the thread that needs them; a late copy also
//   makes a missing wait show as stale data instead of hiding it.
//   worker_min_bytes = 0 hands every transfer to the worker.
// - A transfer is validated (validate_transfer) right before it is copied.
//   A failure (ErrorCode::invalid_plan, nothing copied) is kept with its id:
//   wait(id) rethrows it on the waiting thread; wait_all() rethrows the first
//   pending failure and forgets the others (one report per run). Later
//   transfers still run.
// - Waits block on a condition variable when another thread is copying;
//   nothing spins. Waiting on an id that was never issued is
//   ErrorCode::internal.
// - is_complete() reports without performing anything: a small transfer
//   nobody waited for may stay outstanding.
// - counters() counts completed, successful transfers only.
// - The caller keeps the touched bytes unused until the wait returns; the
//   wait orders the copy before whatever follows it.
// - issue() allocates only when more transfers are outstanding than ever
//   before (the queue is a ring that grows and then stays).
// - The destructor performs the queued transfers, then joins the worker.
//   The Memories must outlive the engine.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <map>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "wren/runtime/dma_counters.h"
#include "wren/runtime/dma_transfer.h"
#include "wren/runtime/memory.h"

namespace wren::runtime {

struct DmaId {
  uint64_t value = 0;
  friend auto operator<=>(const DmaId&, const DmaId&) = default;
};

struct DmaOptions {
  // worker_min_bytes that never wakes the worker: waiters copy everything.
  static constexpr uint64_t kWaitersOnly = UINT64_MAX;
  // Outstanding bytes from which the worker thread is woken to copy them.
  uint64_t worker_min_bytes = 64 * 1024;
};

class DmaEngine {
 public:
  explicit DmaEngine(Memories& memories, DmaOptions options = {});
  ~DmaEngine();
  DmaEngine(const DmaEngine&) = delete;
  DmaEngine& operator=(const DmaEngine&) = delete;

  DmaId issue(const DmaTransfer& transfer);
  // Issues the transfers in order under one lock; returns the last one's id
  // (DmaId{} when `transfers` is empty).
  DmaId issue(std::span<const DmaTransfer> transfers);
  void wait(DmaId id);
  void wait_all();
  // True once the transfer has been performed (or has failed).
  bool is_complete(DmaId id) const;

  DmaCounters counters() const;
  void reset_counters();

 private:
  struct Pending {
    DmaId id;
    DmaTransfer transfer;
  };

  void push_locked(const DmaTransfer& transfer);
  void wake_worker_if_due(std::unique_lock<std::mutex>& lock);
  // Performs outstanding transfers up to `id` as the performer; called with
  // the lock held and no other performer, returns with it held.
  void perform_locked(std::unique_lock<std::mutex>& lock, uint64_t id);
  void wait_until_locked(std::unique_lock<std::mutex>& lock, uint64_t id);
  void worker_main();
  void check_issued_locked(DmaId id) const;

  Memories& memories_;
  const DmaOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable worker_cv_;  // worker waits for work
  std::condition_variable done_cv_;    // waiters wait for another performer
  // Outstanding transfers: a ring, ring_[(head_ + i) % ring_.size()], i < count_.
  std::vector<Pending> ring_;
  std::size_t head_ = 0, count_ = 0;
  uint64_t queued_bytes_ = 0;  // of the outstanding transfers (saturating)
  uint64_t last_issued_ = 0;
  uint64_t last_completed_ = 0;
  bool performing_ = false;  // a thread is copying (the FIFO has one performer)
  bool worker_due_ = false;  // the worker should drain the queue
  int blocked_waiters_ = 0;  // threads in done_cv_.wait
  std::map<uint64_t, std::exception_ptr> failures_;  // by id, not yet reported
  DmaCounters counters_;
  bool stopping_ = false;
  std::thread worker_;  // last: starts after everything above exists
};

}  // namespace wren::runtime
