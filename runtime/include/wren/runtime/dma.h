// The emulated cluster DMA: performs DmaTransfers between the Memories'
// arenas on its own worker thread, in issue order, with asynchronous
// completion.
//
//   DmaEngine dma(memories);
//   DmaId next = dma.issue(load_tile(i + 1));  // returns at once
//   compute(i);                                 // overlaps with the copy
//   dma.wait(next);                             // tile i + 1 is in L1
//
// Contract:
// - issue() only enqueues; it may be called from any thread, including the
//   cluster cores. Ids increase from 1 in issue order; transfers complete in
//   that order (a FIFO, like GAP8's cluster DMA), so wait(id) also means
//   every earlier transfer is done.
// - The worker validates each transfer (validate_transfer) right before
//   copying it. A failure (ErrorCode::invalid_plan, nothing copied) is kept
//   with its id: wait(id) rethrows it on the waiting thread; wait_all()
//   rethrows the first pending failure and forgets the others (one report
//   per run). Later transfers still run.
// - wait(id) and wait_all() block (condition variable, no spinning).
//   Waiting on an id that was never issued is ErrorCode::internal.
// - counters() counts completed, successful transfers only.
// - The caller keeps the touched bytes unused until the wait returns; the
//   wait orders the copy before whatever follows it.
// - The destructor finishes the queued transfers, then joins the worker.
//   The Memories must outlive the engine.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "wren/runtime/dma_counters.h"
#include "wren/runtime/dma_transfer.h"
#include "wren/runtime/memory.h"

namespace wren::runtime {

struct DmaId {
  uint64_t value = 0;
  friend auto operator<=>(const DmaId&, const DmaId&) = default;
};

class DmaEngine {
 public:
  explicit DmaEngine(Memories& memories);
  ~DmaEngine();
  DmaEngine(const DmaEngine&) = delete;
  DmaEngine& operator=(const DmaEngine&) = delete;

  DmaId issue(const DmaTransfer& transfer);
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

  void worker_main();
  void check_issued_locked(DmaId id) const;

  Memories& memories_;
  mutable std::mutex mutex_;
  std::condition_variable queue_cv_;  // worker waits for work
  std::condition_variable done_cv_;   // waiters wait for completions
  std::deque<Pending> queue_;
  uint64_t last_issued_ = 0;
  uint64_t last_completed_ = 0;
  std::map<uint64_t, std::exception_ptr> failures_;  // by id, not yet reported
  DmaCounters counters_;
  bool stopping_ = false;
  std::thread worker_;  // last: starts after everything above exists
};

}  // namespace wren::runtime
