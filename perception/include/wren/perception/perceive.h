// The perception chain after the CNN, one control step at a time:
//   global: v = v_t·(1 − p_col), yaw = θ_CNN·θ̇_t (PULP-Dronet's flight law);
//   fused:  (1_a, yaw steps) = table[class(θ_CNN)][class(x_dmax)],
//           v = 1_a · step(d_C) · v_t, yaw = steps · θ̇_t / 2;
//   local:  fused with p_col = 0 and θ_CNN = 0 forced (CNN ignored);
// then the optional low-pass and emergency brake, whose memory is the
// caller's PerceptionState (one per flight; no global state).
//
// Usage:
//   PerceptionParams params;             // or from a manifest / plan
//   validate_perception(params);
//   PerceptionState state;
//   for each step: out = perceive(params, state, cnn, &tof_frame);
#pragma once

#include <optional>
#include <string_view>

#include "wren/perception/control.h"
#include "wren/perception/crop.h"
#include "wren/perception/decode.h"
#include "wren/perception/fusion.h"
#include "wren/perception/local_perception.h"

namespace wren::perception {

enum class PerceptionMode : uint8_t { fused, global, local };

std::string_view mode_name(PerceptionMode mode);
std::optional<PerceptionMode> parse_mode(std::string_view name);

struct PerceptionParams {
  PerceptionMode mode = PerceptionMode::fused;
  CropParams crop;
  DecodeParams decode;
  LocalPerceptionParams local;
  FusionParams fusion;
  ControlParams control;
  FilterParams filter;
};

// Validates every part; throws Error(invalid_config) naming the parameter.
void validate_perception(const PerceptionParams& params);

// Previous outputs for the low-pass filter.
struct PerceptionState {
  float forward_mps = 0.0f;
  float yaw_rate_dps = 0.0f;
};

struct PerceptionOutput {
  // Local perception (x_dmax = -1, d_c_mm = -1 when no ToF frame was given).
  int x_dmax = -1;
  Direction x_class = Direction::straight;
  int32_t d_c_mm = -1;
  // Global perception as used (after the mode's forcing).
  float steering = 0.0f;
  float collision = 0.0f;
  Direction cnn_class = Direction::straight;
  // Commands.
  int agreement = 1;  // 1_a; always 1 in global mode (no veto)
  float yaw_rate_dps = 0.0f;
  float forward_mps = 0.0f;
  bool braked = false;
};

// `tof` may be null only in global mode (Error(invalid_data) otherwise).
PerceptionOutput perceive(const PerceptionParams& params, PerceptionState& state,
                          const CnnOutputs& cnn, const ToFFrame* tof);

}  // namespace wren::perception
