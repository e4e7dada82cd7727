#include "wren/runtime/dma.h"

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include "wren/base/error.h"

namespace wren::runtime {
namespace {

// Transfers a performer takes off the ring per lock round trip.
constexpr std::size_t kBatch = 16;

uint64_t add_saturating(uint64_t a, uint64_t b) {
  return a > std::numeric_limits<uint64_t>::max() - b ? std::numeric_limits<uint64_t>::max()
                                                      : a + b;
}

}  // namespace

DmaEngine::DmaEngine(Memories& memories, DmaOptions options)
    : memories_(memories), options_(options), ring_(kBatch), worker_([this] { worker_main(); }) {}

DmaEngine::~DmaEngine() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  worker_cv_.notify_one();
  worker_.join();
}

void DmaEngine::push_locked(const DmaTransfer& transfer) {
  if (count_ == ring_.size()) {
    std::vector<Pending> grown(ring_.size() * 2);
    for (std::size_t i = 0; i < count_; ++i) grown[i] = ring_[(head_ + i) % ring_.size()];
    ring_ = std::move(grown);
    head_ = 0;
  }
  ring_[(head_ + count_) % ring_.size()] = Pending{DmaId{++last_issued_}, transfer};
  ++count_;
  queued_bytes_ = add_saturating(queued_bytes_, transfer_bytes(transfer));
}

void DmaEngine::wake_worker_if_due(std::unique_lock<std::mutex>& lock) {
  if (worker_due_ || queued_bytes_ < options_.worker_min_bytes) return;
  worker_due_ = true;
  lock.unlock();
  worker_cv_.notify_one();
}

DmaId DmaEngine::issue(const DmaTransfer& transfer) {
  std::unique_lock lock(mutex_);
  push_locked(transfer);
  const DmaId id{last_issued_};
  wake_worker_if_due(lock);
  return id;
}

DmaId DmaEngine::issue(std::span<const DmaTransfer> transfers) {
  if (transfers.empty()) return DmaId{};
  std::unique_lock lock(mutex_);
  for (const DmaTransfer& t : transfers) push_locked(t);
  const DmaId id{last_issued_};
  wake_worker_if_due(lock);
  return id;
}

void DmaEngine::check_issued_locked(DmaId id) const {
  if (id.value == 0 || id.value > last_issued_) {
    fail(ErrorCode::internal, "dma: wait on transfer {} which was never issued (last issued {})",
         id.value, last_issued_);
  }
}

void DmaEngine::perform_locked(std::unique_lock<std::mutex>& lock, uint64_t id) {
  performing_ = true;
  std::array<Pending, kBatch> batch;
  std::array<std::exception_ptr, kBatch> errors;
  while (last_completed_ < id && count_ > 0) {
    const std::size_t n =
        std::min({kBatch, count_, static_cast<std::size_t>(id - last_completed_)});
    for (std::size_t i = 0; i < n; ++i) {
      batch[i] = ring_[head_];
      head_ = (head_ + 1) % ring_.size();
      queued_bytes_ -= std::min(queued_bytes_, transfer_bytes(batch[i].transfer));
    }
    count_ -= n;
    lock.unlock();
    for (std::size_t i = 0; i < n; ++i) {
      try {
        copy_transfer(memories_, batch[i].transfer);
      } catch (const Error& e) {
        errors[i] = std::make_exception_ptr(
            Error(e.code(), fmt::format("{} (DMA transfer {})", e.what(), batch[i].id.value)));
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
    lock.lock();
    for (std::size_t i = 0; i < n; ++i) {
      if (errors[i]) {
        // Moved: this thread must not keep a reference once a waiter may rethrow it.
        failures_.emplace(batch[i].id.value, std::move(errors[i]));
        errors[i] = nullptr;
      } else {
        counters_.add(batch[i].transfer);
      }
    }
    last_completed_ = batch[n - 1].id.value;
    if (blocked_waiters_ > 0) done_cv_.notify_all();
  }
  performing_ = false;
  if (blocked_waiters_ > 0) done_cv_.notify_all();
}

void DmaEngine::wait_until_locked(std::unique_lock<std::mutex>& lock, uint64_t id) {
  while (last_completed_ < id) {
    if (!performing_) {
      perform_locked(lock, id);
      continue;
    }
    ++blocked_waiters_;
    done_cv_.wait(lock);
    --blocked_waiters_;
  }
}

void DmaEngine::wait(DmaId id) {
  std::unique_lock lock(mutex_);
  check_issued_locked(id);
  wait_until_locked(lock, id.value);
  const auto failure = failures_.find(id.value);
  if (failure == failures_.end()) return;
  std::exception_ptr error = std::move(failure->second);
  failures_.erase(failure);
  lock.unlock();
  std::rethrow_exception(std::move(error));
}

void DmaEngine::wait_all() {
  std::unique_lock lock(mutex_);
  wait_until_locked(lock, last_issued_);
  if (failures_.empty()) return;
  std::exception_ptr error = std::move(failures_.begin()->second);
  failures_.clear();
  lock.unlock();
  std::rethrow_exception(std::move(error));
}

bool DmaEngine::is_complete(DmaId id) const {
  std::lock_guard lock(mutex_);
  check_issued_locked(id);
  return last_completed_ >= id.value;
}

DmaCounters DmaEngine::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

void DmaEngine::reset_counters() {
  std::lock_guard lock(mutex_);
  counters_ = DmaCounters{};
}

void DmaEngine::worker_main() {
  std::unique_lock lock(mutex_);
  for (;;) {
    worker_cv_.wait(lock, [this] { return stopping_ || worker_due_; });
    worker_due_ = false;
    wait_until_locked(lock, last_issued_);
    if (stopping_ && count_ == 0) return;  // everything queued is done
  }
}

}  // namespace wren::runtime
