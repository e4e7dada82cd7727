// Velocity commands: the forward-speed staircase over d_C, the speed and yaw
// targets, and the optional low-pass filter and emergency brake of
// PULP-Dronet's flight code (tiny-pulp-dronet-v3 crazyflie-dronet-app).
#pragma once

#include <cstdint>

namespace wren::perception {

// step(d_C): the fraction of v_t allowed at the central distance d_C.
//   d_C ≥ react_mm            → level_far   (1.0)
//   slow_mm ≤ d_C < react_mm  → level_react (0.5)
//   stop_mm ≤ d_C < slow_mm   → level_slow  (0.25)
//   d_C < stop_mm             → level_stop  (0.0)
// Thresholds from the ToF-only navigation of Müller et al. (Matrix_ToF_Drones).
struct StaircaseParams {
  int32_t react_mm = 1400;
  int32_t slow_mm = 700;
  int32_t stop_mm = 400;
  float level_far = 1.0f;
  float level_react = 0.5f;
  float level_slow = 0.25f;
  float level_stop = 0.0f;
};

float staircase_level(int32_t d_c_mm, const StaircaseParams& params);

struct ControlParams {
  float target_speed_mps = 1.5f;   // v_t
  float max_yaw_rate_dps = 60.0f;  // θ̇_t
  float target_height_m = 0.5f;    // flight height (passed through to the setpoint)
  StaircaseParams staircase;
};

// Both off by default. The low-pass is the flight code's
// out = (1 − α)·new + α·previous output, per command, starting from 0; the
// brake sets the forward speed to 0 when p_col > brake_collision (after the
// low-pass; the braked value is the next frame's "previous output").
struct FilterParams {
  bool low_pass = false;
  float alpha_forward = 0.3f;  // ALPHA_VEL of the v3 flight code
  float alpha_yaw = 0.3f;      // ALPHA_YAW of the v3 flight code
  bool emergency_brake = false;
  float brake_collision = 0.7f;  // CRITICAL_PROB_COLL of the flight code
};

// Throws Error(invalid_config): a field outside its range (parameters.h:
// thresholds ≥ 0, levels and brake threshold in [0, 1], finite positive
// speeds, α in [0, 1)), thresholds not strictly decreasing, or levels
// increasing towards the obstacle.
void validate_control(const ControlParams& control, const FilterParams& filter);

}  // namespace wren::perception
