#include "wren/formats/tof_csv.h"

#include <string_view>

#include "checked_error.h"
#include "wren/fuzz/targets.h"

namespace wren::fuzz {

void tof_csv(std::span<const uint8_t> bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  expect_success_or_error([&] {
    const auto frames = formats::parse_tof_csv(text, "fuzz_ToF.csv");
    // The reader's guarantee that nearest_tof_frame relies on.
    if (frames.empty())
      throw ContractViolation("parse_tof_csv returned no frames without an error");
    (void)formats::nearest_tof_frame(frames, frames.back().timestamp_ms + 1);
  });
}

}  // namespace wren::fuzz
