#include "wren/replay/commands_csv.h"

#include <fmt/format.h>

namespace wren::replay {

std::string commands_csv_header(std::size_t raw_outputs, int steering_index, int collision_index,
                                const std::vector<perception::PerceptionMode>& modes) {
  std::string h = "timestamp_ms,tof_timestamp_ms";
  for (std::size_t k = 0; k < raw_outputs; ++k) {
    if (static_cast<int>(k) == steering_index) {
      h += ",raw_steering";
    } else if (static_cast<int>(k) == collision_index) {
      h += ",raw_collision";
    } else {
      h += fmt::format(",raw_{}", k);
    }
  }
  static constexpr const char* kPerMode[] = {"steering",    "collision", "x_dmax",
                                             "d_c_mm",      "agreement", "yaw_rate_dps",
                                             "forward_mps", "decision"};
  for (perception::PerceptionMode m : modes) {
    for (const char* name : kPerMode) {
      h += modes.size() == 1 ? fmt::format(",{}", name)
                             : fmt::format(",{}_{}", name, perception::mode_name(m));
    }
  }
  return h + "\n";
}

std::string commands_csv_row(const FrameRecord& r, const perception::PerceptionParams& params) {
  std::string row = fmt::format("{},{}", r.timestamp_ms, r.tof_timestamp_ms);
  for (int32_t v : r.raw) row += fmt::format(",{}", v);
  for (const perception::PerceptionOutput& o : r.modes) {
    row +=
        fmt::format(",{},{},{},{},{},{},{},{}", o.steering, o.collision, o.x_dmax, o.d_c_mm,
                    o.agreement, o.yaw_rate_dps, o.forward_mps, decision_name(decide(o, params)));
  }
  return row + "\n";
}

}  // namespace wren::replay
