// What `wren run` and `wren bench` need besides the plan: the network input
// from an image or a DORY input file, and the output quantum and camera
// crop from a model manifest (the plan does not carry them yet).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "wren/perception/crop.h"
#include "wren/runtime/plan_binding.h"

namespace wren::cli {

struct InputContext {
  perception::CropParams crop;
  float quantum = 0.0006f;
  std::string quantum_source = "default";
  std::string quantum_note;  // printed when the quantum is a default
};

// From `manifest` (models/*.toml) when given, else the manifest defaults
// (crop row 44 col 62, quantum 0.0006 of the v3 flight firmware).
InputContext input_context(const std::string& manifest);

// The input tensor's bytes: a DORY input file (.txt) or a grayscale image
// (200x200, or a camera frame cropped by `context.crop`). Error(invalid_data)
// naming the file when it does not fit the plan's input tensor.
std::vector<std::byte> read_network_input(const std::filesystem::path& file,
                                          const runtime::BoundTensor& input,
                                          const InputContext& context);

}  // namespace wren::cli
