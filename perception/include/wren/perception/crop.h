// Camera pre-processing node: PULP-Dronet takes a 200x200 window cut from the
// AI-deck's 324x244 Himax frame at row 44, column 62 (as the pulp-dronet v3
// GAP8 application does). A frame that already has the output size passes
// through unchanged.
#pragma once

#include <cstdint>
#include <span>

namespace wren::perception {

struct CropParams {
  int32_t camera_width = 324;
  int32_t camera_height = 244;
  int32_t top = 44;   // first camera row copied
  int32_t left = 62;  // first camera column copied
  int32_t width = 200;
  int32_t height = 200;
};

// Throws Error(invalid_config) when the window does not lie inside the frame
// or a size is not positive (parameters.h).
void validate_crop(const CropParams& params);

// `pixels` is a row-major 8-bit grayscale frame of width x height, which must
// be either the camera size or already the output size; `out` must hold
// params.width * params.height bytes. Throws Error(invalid_data) naming the
// expected and actual sizes otherwise.
void crop_camera_frame(std::span<const uint8_t> pixels, int32_t width, int32_t height,
                       const CropParams& params, std::span<uint8_t> out);

}  // namespace wren::perception
