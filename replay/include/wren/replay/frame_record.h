// What a replay keeps of one camera frame: its pairing, the raw CNN outputs
// and the perception result of every requested mode.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "wren/perception/perceive.h"

namespace wren::replay {

struct FrameRecord {
  int64_t timestamp_ms = 0;
  int64_t tof_timestamp_ms = 0;
  std::size_t tof_index = 0;
  std::vector<int32_t> raw;                         // the plan's int32 outputs
  perception::CnnOutputs cnn;                       // decoded
  std::vector<perception::PerceptionOutput> modes;  // one per requested mode
};

// The turn a command amounts to: yaw > η·θ̇_t is left, yaw < −η·θ̇_t right,
// else straight (η and θ̇_t of the fusion and control parameters). Fused and
// local yaw rates are multiples of θ̇_t/2, so for them this is the sign;
// the dead band keeps global mode's continuous yaw = θ·θ̇_t consistent with
// the fusion's θ classes.
enum class Decision : uint8_t { left, straight, right };
std::string_view decision_name(Decision d);
Decision decide(const perception::PerceptionOutput& out,
                const perception::PerceptionParams& params);
// Stop: the command's forward speed is exactly 0.
inline bool is_stop(const perception::PerceptionOutput& out) {
  return out.forward_mps == 0.0f;
}

}  // namespace wren::replay
