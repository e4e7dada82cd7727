// The cycle model's predictions for the published GAP8 measurements listed
// in models/targets/gap8_calibration.md, recomputed from the model so that
// the table cannot go stale.
#pragma once

#include <string>
#include <vector>

#include "wren/backend/target.h"

namespace wren::testing {

struct CalibrationPoint {
  std::string id;
  double measured = 0;
  double predicted = 0;
};

// Ids: pulpnn_best_mac_per_cycle, gapsdk_conv5x5_8core_cycles,
// gapsdk_conv5x5_1core_cycles, dronet_fps, mobilenet_v1_128_fps.
double predict(const std::string& id, const backend::Target& target);

}  // namespace wren::testing
