#include "wren/replay/decode_pipeline.h"

#include "wren/base/error.h"

namespace wren::replay {

DecodePipeline::DecodePipeline(std::span<const CameraFrame> frames,
                               const perception::CropParams& crop,
                               const DecodePipelineOptions& options)
    : frames_(frames), crop_(crop), options_(options) {
  WREN_ASSERT(options_.depth >= 1 && options_.workers >= 0);
  slots_.resize(options_.workers == 0 ? 1 : options_.depth);
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { work(); });
}

DecodePipeline::~DecodePipeline() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  free_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void DecodePipeline::work() {
  for (;;) {
    std::size_t index = 0;
    {
      std::unique_lock lock(mutex_);
      // A frame may be claimed once its slot's previous frame was consumed.
      free_cv_.wait(lock, [&] {
        return stop_ || next_claim_ >= frames_.size() || next_claim_ < released_ + slots_.size();
      });
      if (stop_ || next_claim_ >= frames_.size()) return;
      index = next_claim_++;
    }
    Slot& slot = slots_[index % slots_.size()];
    // The slot is owned by this worker until it sets ready (the consumer only
    // reads slots whose index it waits for, and nobody else claims it).
    slot.error = nullptr;
    try {
      decode_camera_frame(frames_[index].image, crop_, options_.keep_camera, slot.frame);
    } catch (...) {
      slot.error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      slot.index = index;
      slot.ready = true;
    }
    ready_cv_.notify_all();
  }
}

const DecodedFrame& DecodePipeline::next() {
  WREN_ASSERT(next_out_ < frames_.size());
  if (workers_.empty()) {
    Slot& slot = slots_[0];
    decode_camera_frame(frames_[next_out_].image, crop_, options_.keep_camera, slot.frame);
    ++next_out_;
    return slot.frame;
  }
  std::unique_lock lock(mutex_);
  const std::size_t index = next_out_;
  Slot& slot = slots_[index % slots_.size()];
  // The slot the caller held (the previous frame) becomes free now.
  if (index > 0) {
    slots_[(index - 1) % slots_.size()].ready = false;
    released_ = index;
  }
  lock.unlock();
  free_cv_.notify_all();
  lock.lock();
  ready_cv_.wait(lock, [&] { return slot.ready && slot.index == index; });
  next_out_ = index + 1;
  if (slot.error) {
    std::exception_ptr e = std::move(slot.error);
    slot.error = nullptr;
    std::rethrow_exception(e);
  }
  return slot.frame;
}

}  // namespace wren::replay
