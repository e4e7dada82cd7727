#include "wren/perception/fusion.h"

#include "wren/base/error.h"

namespace wren::perception {

FusionTable default_fusion_table() {
  using D = Direction;
  FusionTable t;
  const auto set = [&t](D cnn, D tof, uint8_t agreement, int8_t half_steps) {
    t.agreement[static_cast<size_t>(fusion_cell(cnn, tof))] = agreement;
    t.yaw_half_steps[static_cast<size_t>(fusion_cell(cnn, tof))] = half_steps;
  };
  set(D::left, D::left, 1, 2);
  set(D::left, D::straight, 1, 1);
  set(D::left, D::right, 0, -2);  // "S": turn where the depth map is free
  set(D::straight, D::left, 1, 1);
  set(D::straight, D::straight, 1, 0);
  set(D::straight, D::right, 1, -1);
  set(D::right, D::left, 0, 2);  // "S"
  set(D::right, D::straight, 1, -1);
  set(D::right, D::right, 1, -2);
  return t;
}

void validate_fusion_table(const FusionTable& t, std::string_view origin) {
  for (int cnn = 0; cnn < kDirections; ++cnn) {
    for (int tof = 0; tof < kDirections; ++tof) {
      const auto i = static_cast<size_t>(cnn * kDirections + tof);
      const auto cnn_name = direction_name(static_cast<Direction>(cnn));
      const auto tof_name = direction_name(static_cast<Direction>(tof));
      if (t.agreement[i] > 1) {
        fail(ErrorCode::invalid_config, "{}: fusion cell cnn={} tof={}: agreement {} is not 0 or 1",
             origin, cnn_name, tof_name, t.agreement[i]);
      }
      if (t.yaw_half_steps[i] < -2 || t.yaw_half_steps[i] > 2) {
        fail(ErrorCode::invalid_config,
             "{}: fusion cell cnn={} tof={}: yaw of {}/2 max rates is outside [-1, 1]", origin,
             cnn_name, tof_name, t.yaw_half_steps[i]);
      }
    }
  }
}

}  // namespace wren::perception
