// commands.csv of a replay: a header, then one row per camera frame.
//
// Columns: timestamp_ms, tof_timestamp_ms, the raw int32 outputs
// (raw_steering, raw_collision for the plan's heads, raw_<k> for any other
// output k), then for each requested mode: steering, collision (θ_CNN and
// p_col as the mode used them: 0 in local mode), x_dmax, d_c_mm, agreement,
// yaw_rate_dps, forward_mps, decision (frame_record.h). With several modes
// each of these names ends in _<mode> (steering_fused, ...).
// Floats are written in their shortest round-trip decimal form, so equal
// rows mean equal bits.
#pragma once

#include <string>
#include <vector>

#include "wren/perception/perceive.h"
#include "wren/replay/frame_record.h"

namespace wren::replay {

std::string commands_csv_header(std::size_t raw_outputs, int steering_index, int collision_index,
                                const std::vector<perception::PerceptionMode>& modes);
std::string commands_csv_row(const FrameRecord& record, const perception::PerceptionParams& params);

}  // namespace wren::replay
