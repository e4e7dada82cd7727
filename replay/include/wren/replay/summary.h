// The summary printed at the end of a replay: frames, time, frames/s, the
// share of frames per decision (left / straight / right, and stop) in each
// mode, and the frames on which two modes disagree.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "wren/perception/perceive.h"
#include "wren/replay/frame_record.h"

namespace wren::replay {

struct ModeShares {
  perception::PerceptionMode mode = perception::PerceptionMode::fused;
  std::size_t left = 0, straight = 0, right = 0;  // decide()
  std::size_t stop = 0;                           // forward speed 0
  std::size_t vetoed = 0;                         // agreement 0
};

struct ModeDisagreement {
  perception::PerceptionMode a = perception::PerceptionMode::fused,
                             b = perception::PerceptionMode::global;
  std::size_t decision = 0;  // frames whose left/straight/right differ
  std::size_t stop = 0;      // frames where exactly one of the two stops
};

struct ReplaySummary {
  std::string flight;
  std::size_t frames = 0;
  double seconds = 0;  // decoding, inference, perception and outputs
  double frames_per_second() const {
    return seconds > 0 ? static_cast<double>(frames) / seconds : 0;
  }
  std::vector<ModeShares> modes;
  std::vector<ModeDisagreement> disagreements;  // every pair of modes
};

// Counts (not time) from the records.
ReplaySummary summarise(const std::vector<FrameRecord>& records,
                        const perception::PerceptionParams& params,
                        const std::vector<perception::PerceptionMode>& modes);

std::string format_summary(const ReplaySummary& summary);

}  // namespace wren::replay
