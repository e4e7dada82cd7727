#include "checked_error.h"
#include "wren/frontend/import.h"
#include "wren/fuzz/targets.h"

namespace wren::fuzz {

void onnx_import(std::span<const uint8_t> bytes) {
  const ScratchFile file("model", ".onnx", bytes);
  // `wren check` first (it reports per node), then the import `wren compile` runs.
  expect_success_or_error([&] { (void)frontend::check_onnx(file.path()); });
  expect_success_or_error([&] { (void)frontend::import_onnx(file.path()); });
}

}  // namespace wren::fuzz
