#include <array>

#include "wren/fuzz/targets.h"

namespace wren::fuzz {

std::span<const Target> all_targets() {
  static constexpr std::array<Target, 8> kTargets{{
      {"onnx_import", &onnx_import},
      {"plan_bind", &plan_bind},
      {"tof_csv", &tof_csv},
      {"dory_golden", &dory_golden},
      {"manifest", &manifest},
      {"target_toml", &target_toml},
      {"fusion_table", &fusion_table},
      {"image", &image},
  }};
  return kTargets;
}

}  // namespace wren::fuzz
