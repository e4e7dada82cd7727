#include "wren/replay/cnn_step.h"

#include "wren/base/error.h"

namespace wren::replay {

CnnStep::CnnStep(const std::filesystem::path& plan_file, const runtime::ExecOptions& options)
    : executor_(plan_file, options) {
  const runtime::BoundTensor& in = executor_.input_tensor();
  if (in.c != 1 || in.dtype != kernels::DType::u8) {
    fail(ErrorCode::invalid_plan,
         "{}: the plan's input {} is {}x{}x{} {}, expected a u8 grayscale image",
         plan_file.string(), in.name, in.h, in.w, in.c, kernels::dtype_name(in.dtype));
  }
  if (executor_.plan().outputs.empty())
    fail(ErrorCode::invalid_plan, "{}: the plan has no output", plan_file.string());
}

std::span<const int32_t> CnnStep::run(std::span<const uint8_t> input) {
  return executor_.run(std::as_bytes(input)).outputs;
}

int CnnStep::input_width() const {
  return executor_.input_tensor().w;
}

int CnnStep::input_height() const {
  return executor_.input_tensor().h;
}

}  // namespace wren::replay
