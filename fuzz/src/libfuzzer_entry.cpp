// libFuzzer entry point; compiled once per target with
// -DWREN_FUZZ_TARGET=<function in wren::fuzz>.
#include <cstddef>
#include <cstdint>

#include "wren/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wren::fuzz::WREN_FUZZ_TARGET(std::span<const uint8_t>(data, size));
  return 0;
}
