#include "wren/formats/manifest.h"

#include <string_view>

#include "checked_error.h"
#include "wren/fuzz/targets.h"

namespace wren::fuzz {

void manifest(std::span<const uint8_t> bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  // A [fusion] table is looked up beside this (nonexistent) folder: Error(io).
  expect_success_or_error(
      [&] { (void)formats::parse_manifest(text, "/nonexistent/wren-fuzz/manifest.toml"); });
}

}  // namespace wren::fuzz
