// Grayscale camera images (PGM, PNG, JPEG) read through OpenCV, and the
// listing of the image files of a folder.
//
//   auto files = formats::list_image_files("flights/O0/images");  // sorted
//   formats::GrayImage img = formats::load_gray_image(files[0]);
//   formats::GrayImage in = formats::load_network_input(files[0], crop);  // 200x200
//
// Errors: Error(io) when a file or folder cannot be read; Error(invalid_data)
// naming the file when it is not an 8-bit single-channel image or has a size
// the caller cannot use.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "wren/perception/crop.h"

namespace wren::formats {

struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // row-major, width * height
};

// An 8-bit single-channel image; colour or 16-bit files are rejected rather
// than converted, so that a wrong data set is noticed.
GrayImage load_gray_image(const std::filesystem::path& path);

// The network input cut from a camera frame (params.camera_width x
// camera_height) or a frame that already has the output size, as the
// perception crop node does.
GrayImage load_network_input(const std::filesystem::path& path,
                             const perception::CropParams& params);

// Files with extension .pgm, .png, .jpg or .jpeg (any case) directly inside
// `dir`, sorted by path. Error(io) when `dir` is not a folder, Error(invalid_data)
// when it holds no image.
std::vector<std::filesystem::path> list_image_files(const std::filesystem::path& dir);

// Each entry is a file (kept as given) or a folder (its image files); the
// result keeps the order of `entries`.
std::vector<std::filesystem::path> expand_image_paths(
    const std::vector<std::filesystem::path>& entries);

}  // namespace wren::formats
