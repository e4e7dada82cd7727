#include "wren/replay/frame_record.h"

namespace wren::replay {

std::string_view decision_name(Decision d) {
  switch (d) {
    case Decision::left: return "left";
    case Decision::straight: return "straight";
    case Decision::right: return "right";
  }
  return "?";
}

Decision decide(const perception::PerceptionOutput& out,
                const perception::PerceptionParams& params) {
  const float band = params.fusion.eta * params.control.max_yaw_rate_dps;
  if (out.yaw_rate_dps > band) return Decision::left;
  if (out.yaw_rate_dps < -band) return Decision::right;
  return Decision::straight;
}

}  // namespace wren::replay
