// Helpers shared by the perception tests: synthetic ToF frames, error checks,
// and the locations of the repository and the reference data.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "expect_error.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"
#include "wren/perception/tof_frame.h"

namespace wren::perception::test {

using wren::test::expect_error;
using wren::test::source_dir;

// Every zone valid (1 target, status 5) at `distance_mm`.
inline ToFFrame uniform_frame(int32_t distance_mm) {
  ToFFrame f;
  for (auto& z : f.zones) z = ToFZone{distance_mm, 1, 5};
  return f;
}

inline void set_zone(ToFFrame& f, int row, int col, int32_t distance_mm) {
  f.zones[static_cast<size_t>(row * kToFCols + col)] = ToFZone{distance_mm, 1, 5};
}

inline void set_columns(ToFFrame& f, int first_col, int last_col, int32_t distance_mm) {
  for (int r = 0; r < kToFRows; ++r) {
    for (int c = first_col; c <= last_col; ++c) set_zone(f, r, c, distance_mm);
  }
}

// A flight's state_ToF.csv; the reference data must be present.
inline std::filesystem::path flight_tof(const std::string& flight) {
  return find_data("data/flights/" + flight + "/state_ToF.csv");
}

}  // namespace wren::perception::test
