#include "wren/perception/control.h"

#include <cmath>

#include "wren/base/error.h"

namespace wren::perception {

float staircase_level(int32_t d_c_mm, const StaircaseParams& p) {
  if (d_c_mm >= p.react_mm) return p.level_far;
  if (d_c_mm >= p.slow_mm) return p.level_react;
  if (d_c_mm >= p.stop_mm) return p.level_slow;
  return p.level_stop;
}

namespace {

void check_fraction(const char* name, float value) {
  if (!(value >= 0.0f && value <= 1.0f)) {
    fail(ErrorCode::invalid_config, "control: {} must be in [0, 1], got {}", name, value);
  }
}

void check_positive(const char* name, float value) {
  if (!std::isfinite(value) || value <= 0.0f) {
    fail(ErrorCode::invalid_config, "control: {} must be a positive number, got {}", name, value);
  }
}

}  // namespace

void validate_control(const ControlParams& control, const FilterParams& filter) {
  const auto& s = control.staircase;
  if (!(s.react_mm > s.slow_mm && s.slow_mm > s.stop_mm && s.stop_mm >= 0)) {
    fail(ErrorCode::invalid_config,
         "control: staircase thresholds must satisfy react > slow > stop >= 0 mm, got {} / {} / {}",
         s.react_mm, s.slow_mm, s.stop_mm);
  }
  check_fraction("level_far", s.level_far);
  check_fraction("level_react", s.level_react);
  check_fraction("level_slow", s.level_slow);
  check_fraction("level_stop", s.level_stop);
  if (!(s.level_far >= s.level_react && s.level_react >= s.level_slow &&
        s.level_slow >= s.level_stop)) {
    fail(ErrorCode::invalid_config,
         "control: staircase levels must not increase towards the obstacle, got {} / {} / {} / {}",
         s.level_far, s.level_react, s.level_slow, s.level_stop);
  }
  check_positive("target_speed_mps", control.target_speed_mps);
  check_positive("max_yaw_rate_dps", control.max_yaw_rate_dps);
  check_positive("target_height_m", control.target_height_m);
  if (!(filter.alpha_forward >= 0.0f && filter.alpha_forward < 1.0f) ||
      !(filter.alpha_yaw >= 0.0f && filter.alpha_yaw < 1.0f)) {
    fail(ErrorCode::invalid_config, "control: low-pass alphas must be in [0, 1), got {} and {}",
         filter.alpha_forward, filter.alpha_yaw);
  }
  check_fraction("brake_collision", filter.brake_collision);
}

}  // namespace wren::perception
