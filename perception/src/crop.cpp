#include "wren/perception/crop.h"

#include <algorithm>
#include <cstddef>

#include "wren/base/error.h"
#include "wren/perception/parameters.h"

namespace wren::perception {

void validate_crop(const CropParams& p) {
  // The window first: its message says where the window lies.
  if (p.top < 0 || p.left < 0 || int64_t{p.top} + p.height > p.camera_height ||
      int64_t{p.left} + p.width > p.camera_width) {
    fail(ErrorCode::invalid_config,
         "crop: window {}x{} at row {}, column {} does not fit in the {}x{} camera frame", p.width,
         p.height, p.top, p.left, p.camera_width, p.camera_height);
  }
  parameters::check_ranges(parameters::kCrop, p);
}

void crop_camera_frame(std::span<const uint8_t> pixels, int32_t width, int32_t height,
                       const CropParams& p, std::span<uint8_t> out) {
  const bool camera_size = width == p.camera_width && height == p.camera_height;
  const bool output_size = width == p.width && height == p.height;
  if (!camera_size && !output_size) {
    fail(ErrorCode::invalid_data, "crop: expected a {}x{} or {}x{} image, got {}x{}",
         p.camera_width, p.camera_height, p.width, p.height, width, height);
  }
  const size_t in_bytes = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (pixels.size() != in_bytes) {
    fail(ErrorCode::invalid_data, "crop: a {}x{} image needs {} bytes, got {}", width, height,
         in_bytes, pixels.size());
  }
  const size_t out_bytes = static_cast<size_t>(p.width) * static_cast<size_t>(p.height);
  if (out.size() != out_bytes) {
    fail(ErrorCode::internal, "crop: output buffer of {} bytes, expected {}", out.size(),
         out_bytes);
  }
  if (output_size) {
    std::copy(pixels.begin(), pixels.end(), out.begin());
    return;
  }
  for (int32_t r = 0; r < p.height; ++r) {
    const auto row = pixels.subspan(
        static_cast<size_t>(p.top + r) * static_cast<size_t>(width) + static_cast<size_t>(p.left),
        static_cast<size_t>(p.width));
    std::copy(row.begin(), row.end(), out.begin() + static_cast<ptrdiff_t>(r) * p.width);
  }
}

}  // namespace wren::perception
