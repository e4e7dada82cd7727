// The "CNN inference" step of a replay: one call on the runtime executor
// per camera frame. When the perception nodes move into the plan (post
// nodes), this step's result grows; its callers stay one call.
//
//   CnnStep cnn(plan_file, {.mode = runtime::ExecMode::fast, .host_threads = 2});
//   std::span<const int32_t> raw = cnn.run(decoded.input);   // the plan's int32 outputs
//
// The plan's input must be a u8 grayscale tensor (HxWx1); Error(invalid_plan)
// naming the plan file otherwise. run() throws Error(invalid_data) when the
// input has not exactly H*W bytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>

#include "wren/runtime/executor.h"

namespace wren::replay {

class CnnStep {
 public:
  CnnStep(const std::filesystem::path& plan_file, const runtime::ExecOptions& options);

  std::span<const int32_t> run(std::span<const uint8_t> input);

  int input_width() const;
  int input_height() const;
  const runtime::Executor& executor() const { return executor_; }

 private:
  runtime::Executor executor_;
};

}  // namespace wren::replay
