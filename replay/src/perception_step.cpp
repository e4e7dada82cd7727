#include "wren/replay/perception_step.h"

#include "wren/base/error.h"

namespace wren::replay {

PerceptionStep::PerceptionStep(const perception::PerceptionParams& params,
                               std::vector<perception::PerceptionMode> modes)
    : params_(params), modes_(std::move(modes)) {
  WREN_ASSERT(!modes_.empty());
  perception::validate_perception(params_);
  for (perception::PerceptionMode m : modes_) {
    perception::PerceptionParams p = params_;
    p.mode = m;
    per_mode_.push_back(p);
  }
  states_.resize(modes_.size());
}

void PerceptionStep::run(std::span<const int32_t> raw, const perception::ToFFrame& tof,
                         PerceptionStepResult& out) {
  out.cnn = perception::decode_outputs(raw, params_.decode);
  out.modes.resize(modes_.size());
  for (std::size_t i = 0; i < modes_.size(); ++i) {
    out.modes[i] = perception::perceive(per_mode_[i], states_[i], out.cnn, &tof);
  }
}

}  // namespace wren::replay
