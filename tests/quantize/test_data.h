// Data the quantization tests share: the float PULP-Dronet v2 model, its
// calibration images and the held-out images (never the calibration ones),
// found through wren::find_data (missing data fails the test, never skips).
#pragma once

#include <filesystem>
#include <vector>

#include "wren/base/data_path.h"
#include "wren/formats/image.h"

namespace wren::test {

inline std::filesystem::path float_model() {
  return find_data("models/pulp-dronet-v2/pulp_dronet_v2.onnx");
}

inline std::filesystem::path data_dir(const std::string& relative) {
  return find_data(relative);
}

inline std::filesystem::path calibration_dir() {
  return data_dir("data/calibration");
}

// Himax frames plus every `stride`-th camera frame of each flight.
inline std::vector<std::filesystem::path> held_out_images(std::size_t stride) {
  std::vector<std::filesystem::path> images =
      formats::list_image_files(data_dir("data/himax-frames"));
  for (const char* flight : {"O0", "O9", "A0", "R0"}) {
    const auto frames =
        formats::list_image_files(data_dir(std::string("data/flights/") + flight + "/images"));
    for (std::size_t i = 0; i < frames.size(); i += stride) images.push_back(frames[i]);
  }
  return images;
}

}  // namespace wren::test
