// Image dimensions read from a PNG, PGM/PPM or JPEG header without decoding,
// so that a tiny file declaring gigapixels is refused before OpenCV
// allocates for it (OpenCV 4.6 has no header-only probe).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

namespace wren::formats {

struct ImageSize {
  uint64_t width = 0;
  uint64_t height = 0;
};

// nullopt when the bytes are not one of the three formats or the header is
// cut off before the dimensions.
std::optional<ImageSize> probe_image_size(std::span<const uint8_t> bytes);

}  // namespace wren::formats
