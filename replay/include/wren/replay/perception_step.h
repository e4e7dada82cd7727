// The "perception" step of a replay: one call per camera frame into
// perception/ — decoding of the raw CNN outputs, then perceive() once per
// requested mode with the paired ToF frame. Each mode keeps its own
// PerceptionState (the low-pass memory), so the modes never influence each
// other and frames must be given in flight order.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "wren/perception/perceive.h"

namespace wren::replay {

struct PerceptionStepResult {
  perception::CnnOutputs cnn;                       // decoded (steering clamped, p_col)
  std::vector<perception::PerceptionOutput> modes;  // one per requested mode, in order
};

class PerceptionStep {
 public:
  // `params.mode` is ignored: `modes` says which to run. Validates `params`
  // (Error(invalid_config)); `modes` must be non-empty.
  PerceptionStep(const perception::PerceptionParams& params,
                 std::vector<perception::PerceptionMode> modes);

  void run(std::span<const int32_t> raw, const perception::ToFFrame& tof,
           PerceptionStepResult& out);

  const std::vector<perception::PerceptionMode>& modes() const { return modes_; }
  const perception::PerceptionParams& params() const { return params_; }

 private:
  perception::PerceptionParams params_;
  std::vector<perception::PerceptionMode> modes_;
  std::vector<perception::PerceptionParams> per_mode_;
  std::vector<perception::PerceptionState> states_;
};

}  // namespace wren::replay
