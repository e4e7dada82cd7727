// What `wren run` and `wren bench` need besides the plan: the network input
// from an image or a DORY input file, cropped as the perception parameters
// say (the quantum: runtime::resolve_perception).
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
};

// From `manifest` (models/*.toml) when given, else the default crop (row 44,
// column 62).
InputContext input_context(const std::string& manifest);

// The input tensor's bytes: a DORY input file (.txt) or a grayscale image
// (200x200, or a camera frame cropped by `context.crop`). Error(invalid_data)
// naming the file when it does not fit the plan's input tensor.
std::vector<std::byte> read_network_input(const std::filesystem::path& file,
                                          const runtime::BoundTensor& input,
                                          const InputContext& context);

}  // namespace wren::cli
