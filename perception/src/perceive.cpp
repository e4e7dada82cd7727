#include "wren/perception/perceive.h"

#include <algorithm>
#include <cmath>

#include "wren/base/error.h"
#include "wren/perception/parameters.h"

namespace wren::perception {

std::string_view mode_name(PerceptionMode mode) {
  switch (mode) {
    case PerceptionMode::fused: return "fused";
    case PerceptionMode::global: return "global";
    case PerceptionMode::local: return "local";
  }
  return "unknown";
}

std::optional<PerceptionMode> parse_mode(std::string_view name) {
  for (auto m : {PerceptionMode::fused, PerceptionMode::global, PerceptionMode::local}) {
    if (name == mode_name(m)) return m;
  }
  return std::nullopt;
}

void validate_perception(const PerceptionParams& params) {
  validate_crop(params.crop);
  validate_decode(params.decode);
  validate_local_perception(params.local);
  parameters::check_ranges(parameters::kFusion, params.fusion);
  validate_fusion_table(params.fusion.table, "fusion table");
  validate_control(params.control, params.filter);
}

PerceptionOutput perceive(const PerceptionParams& params, PerceptionState& state,
                          const CnnOutputs& cnn, const ToFFrame* tof) {
  const PerceptionMode mode = params.mode;
  if (tof == nullptr && mode != PerceptionMode::global) {
    fail(ErrorCode::invalid_data, "perception: mode '{}' needs a ToF frame", mode_name(mode));
  }
  PerceptionOutput out;
  const bool local_only = mode == PerceptionMode::local;
  out.steering = local_only ? 0.0f : cnn.steering;
  out.collision = local_only ? 0.0f : cnn.collision;
  out.cnn_class = classify_steering(out.steering, params.fusion.eta);

  if (tof != nullptr) {
    const LocalPerception local = local_perception(*tof, params.local);
    out.x_dmax = local.x_dmax;
    out.x_class = local.x_class;
    out.d_c_mm = local.d_c_mm;
  }

  const ControlParams& c = params.control;
  float forward = 0.0f;
  float yaw = 0.0f;
  if (mode == PerceptionMode::global) {
    out.agreement = 1;
    forward = c.target_speed_mps * (1.0f - std::clamp(out.collision, 0.0f, 1.0f));
    yaw = out.steering * c.max_yaw_rate_dps;
  } else {
    const auto cell = static_cast<size_t>(fusion_cell(out.cnn_class, out.x_class));
    out.agreement = params.fusion.table.agreement[cell];
    forward = static_cast<float>(out.agreement) * staircase_level(out.d_c_mm, c.staircase) *
              c.target_speed_mps;
    yaw =
        static_cast<float>(params.fusion.table.yaw_half_steps[cell]) * (c.max_yaw_rate_dps * 0.5f);
  }

  const FilterParams& f = params.filter;
  if (f.low_pass) {
    forward = (1.0f - f.alpha_forward) * forward + f.alpha_forward * state.forward_mps;
    yaw = (1.0f - f.alpha_yaw) * yaw + f.alpha_yaw * state.yaw_rate_dps;
  }
  if (f.emergency_brake && out.collision > f.brake_collision) {
    forward = 0.0f;
    out.braked = true;
  }
  state.forward_mps = forward;
  state.yaw_rate_dps = yaw;
  out.forward_mps = forward;
  out.yaw_rate_dps = yaw;
  return out;
}

}  // namespace wren::perception
