// Camera frames decoded ahead on worker threads, handed out in flight order.
//
//   DecodePipeline pipe(flight.camera, crop, {.workers = 1, .keep_camera = video});
//   for (std::size_t i = 0; i < n; ++i) {
//     const DecodedFrame& f = pipe.next();   // frame i; valid until the next call
//     ...
//   }
//
// Up to `depth` frames are decoded ahead while the caller works on the
// current one (JPEG decoding overlaps inference). Order and content never
// depend on the number of workers. A decoding error is rethrown by next()
// at the frame that failed (so the first failing frame in flight order
// wins). With workers = 0, next() decodes on the calling thread.
// Waiting blocks on a condition variable (no spinning: the host has 2 cores).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "wren/replay/flight.h"

namespace wren::replay {

struct DecodePipelineOptions {
  int workers = 1;
  std::size_t depth = 8;  // frames decoded ahead (>= 1)
  bool keep_camera = false;
};

class DecodePipeline {
 public:
  DecodePipeline(std::span<const CameraFrame> frames, const perception::CropParams& crop,
                 const DecodePipelineOptions& options);
  ~DecodePipeline();  // stops and joins the workers
  DecodePipeline(const DecodePipeline&) = delete;
  DecodePipeline& operator=(const DecodePipeline&) = delete;

  // The next frame in order; Error when it could not be decoded, or
  // Error(internal) past the last frame.
  const DecodedFrame& next();

 private:
  struct Slot {
    std::size_t index = 0;
    bool ready = false;
    DecodedFrame frame;
    std::exception_ptr error;
  };

  void work();

  std::span<const CameraFrame> frames_;
  perception::CropParams crop_;
  DecodePipelineOptions options_;
  std::vector<Slot> slots_;  // frame i lives in slots_[i % depth]
  std::mutex mutex_;
  std::condition_variable ready_cv_;  // a slot became ready
  std::condition_variable free_cv_;   // the consumer advanced
  std::size_t next_claim_ = 0;        // next frame a worker takes
  std::size_t next_out_ = 0;          // next frame next() returns
  std::size_t released_ = 0;          // frames before this one are consumed (slots free)
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace wren::replay
