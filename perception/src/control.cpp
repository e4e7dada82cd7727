#include "wren/perception/control.h"

#include <cmath>

#include "wren/base/error.h"
#include "wren/perception/parameters.h"

namespace wren::perception {

float staircase_level(int32_t d_c_mm, const StaircaseParams& p) {
  if (d_c_mm >= p.react_mm) return p.level_far;
  if (d_c_mm >= p.slow_mm) return p.level_react;
  if (d_c_mm >= p.stop_mm) return p.level_slow;
  return p.level_stop;
}

void validate_control(const ControlParams& control, const FilterParams& filter) {
  parameters::check_ranges(parameters::kControl, control);
  parameters::check_ranges(parameters::kFilter, filter);
  const auto& s = control.staircase;
  if (!(s.react_mm > s.slow_mm && s.slow_mm > s.stop_mm)) {
    fail(ErrorCode::invalid_config,
         "control: staircase thresholds must satisfy react > slow > stop >= 0 mm, got {} / {} / {}",
         s.react_mm, s.slow_mm, s.stop_mm);
  }
  if (!(s.level_far >= s.level_react && s.level_react >= s.level_slow &&
        s.level_slow >= s.level_stop)) {
    fail(ErrorCode::invalid_config,
         "control: staircase levels must not increase towards the obstacle, got {} / {} / {} / {}",
         s.level_far, s.level_react, s.level_slow, s.level_stop);
  }
}

}  // namespace wren::perception
