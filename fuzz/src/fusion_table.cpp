#include <string_view>

#include "checked_error.h"
#include "wren/formats/manifest.h"
#include "wren/fuzz/targets.h"

namespace wren::fuzz {

void fusion_table(std::span<const uint8_t> bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  expect_success_or_error([&] { (void)formats::parse_fusion_table(text, "fuzz_fusion.toml"); });
}

}  // namespace wren::fuzz
