#include <string>

#include "checked_error.h"
#include "wren/backend/target.h"
#include "wren/fuzz/targets.h"

namespace wren::fuzz {

void target_toml(std::span<const uint8_t> bytes) {
  const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  expect_success_or_error([&] {
    const backend::Target t = backend::parse_target(text, "fuzz_target.toml");
    // The validation promises a usable L2 (l2_usable_bytes() would wrap otherwise).
    if (t.l2_reserved_bytes > t.l2_bytes)
      throw ContractViolation("parse_target accepted l2_reserved > l2");
  });
}

}  // namespace wren::fuzz
