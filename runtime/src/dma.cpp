#include "wren/runtime/dma.h"

#include <utility>

#include "wren/base/error.h"

namespace wren::runtime {

DmaEngine::DmaEngine(Memories& memories)
    : memories_(memories), worker_([this] { worker_main(); }) {}

DmaEngine::~DmaEngine() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  queue_cv_.notify_one();
  worker_.join();
}

DmaId DmaEngine::issue(const DmaTransfer& transfer) {
  DmaId id;
  {
    std::lock_guard lock(mutex_);
    id = DmaId{++last_issued_};
    queue_.push_back({id, transfer});
  }
  queue_cv_.notify_one();
  return id;
}

void DmaEngine::check_issued_locked(DmaId id) const {
  if (id.value == 0 || id.value > last_issued_) {
    fail(ErrorCode::internal, "dma: wait on transfer {} which was never issued (last issued {})",
         id.value, last_issued_);
  }
}

void DmaEngine::wait(DmaId id) {
  std::unique_lock lock(mutex_);
  check_issued_locked(id);
  done_cv_.wait(lock, [&] { return last_completed_ >= id.value; });
  const auto failure = failures_.find(id.value);
  if (failure == failures_.end()) return;
  const std::exception_ptr error = failure->second;
  failures_.erase(failure);
  std::rethrow_exception(error);
}

void DmaEngine::wait_all() {
  std::unique_lock lock(mutex_);
  done_cv_.wait(lock, [&] { return last_completed_ == last_issued_; });
  if (failures_.empty()) return;
  const std::exception_ptr error = failures_.begin()->second;
  failures_.clear();
  std::rethrow_exception(error);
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
  for (;;) {
    Pending next;
    {
      std::unique_lock lock(mutex_);
      queue_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything queued is done
      next = queue_.front();
      queue_.pop_front();
    }
    std::exception_ptr error;
    try {
      copy_transfer(memories_, next.transfer);
    } catch (const Error& e) {
      error = std::make_exception_ptr(
          Error(e.code(), fmt::format("{} (DMA transfer {})", e.what(), next.id.value)));
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (error) {
        failures_.emplace(next.id.value, std::move(error));  // drop our reference here
      } else {
        counters_.add(next.transfer);
      }
      last_completed_ = next.id.value;
    }
    done_cv_.notify_all();
  }
}

}  // namespace wren::runtime
