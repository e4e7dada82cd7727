// PNG plot of a replay's commands over time (OpenCV drawing): stacked panels
// sharing the time axis (seconds since the first camera frame):
//   1. CNN steering θ_CNN with the ±η band of the fusion's classes,
//   2. collision probability p_col,
//   3. the ToF free column x_dmax (0..7, left/straight/right bands),
//   4. yaw rate (deg/s), one line per mode,
//   5. forward speed (m/s), one line per mode.
// Axes carry labels, ticks and a legend of the modes. Written atomically.
#pragma once

#include <filesystem>
#include <vector>

#include "wren/perception/perceive.h"
#include "wren/replay/frame_record.h"

namespace wren::replay {

void write_commands_plot(const std::filesystem::path& png, const std::string& title,
                         const std::vector<FrameRecord>& records,
                         const perception::PerceptionParams& params,
                         const std::vector<perception::PerceptionMode>& modes);

}  // namespace wren::replay
