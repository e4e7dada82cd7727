#include "image_header.h"

#include <cctype>

namespace wren::formats {

namespace {

uint32_t big_endian(std::span<const uint8_t> b, std::size_t at, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}

std::optional<ImageSize> png_size(std::span<const uint8_t> b) {
  // 8-byte signature, then the IHDR chunk: length, "IHDR", width, height.
  if (b.size() < 24 || b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R')
    return std::nullopt;
  return ImageSize{big_endian(b, 16, 4), big_endian(b, 20, 4)};
}

// Netpbm: magic, then width and height as decimal tokens separated by
// whitespace and '#' comments.
std::optional<ImageSize> pnm_size(std::span<const uint8_t> b) {
  std::size_t i = 2;
  uint64_t dims[2] = {0, 0};
  for (uint64_t& d : dims) {
    while (i < b.size() && (std::isspace(b[i]) || b[i] == '#')) {
      if (b[i] == '#') {
        while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
      } else {
        ++i;
      }
    }
    if (i >= b.size() || !std::isdigit(b[i])) return std::nullopt;
    while (i < b.size() && std::isdigit(b[i])) {
      d = d * 10 + (b[i] - '0');
      if (d > (uint64_t{1} << 40)) return ImageSize{d, d};  // absurd either way
      ++i;
    }
  }
  return ImageSize{dims[0], dims[1]};
}

bool is_jpeg_frame_marker(uint8_t m) {
  // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

std::optional<ImageSize> jpeg_size(std::span<const uint8_t> b) {
  std::size_t i = 2;  // after SOI
  while (i + 4 <= b.size()) {
    if (b[i] != 0xFF) return std::nullopt;
    const uint8_t marker = b[i + 1];
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      i += 2;  // markers without a length
      continue;
    }
    const uint32_t length = big_endian(b, i + 2, 2);
    if (length < 2) return std::nullopt;
    if (is_jpeg_frame_marker(marker)) {
      // length, precision, height, width
      if (i + 9 > b.size()) return std::nullopt;
      return ImageSize{big_endian(b, i + 7, 2), big_endian(b, i + 5, 2)};
    }
    if (marker == 0xDA || marker == 0xD9) return std::nullopt;  // scan before any frame header
    i += 2 + length;
  }
  return std::nullopt;
}

}  // namespace

std::optional<ImageSize> probe_image_size(std::span<const uint8_t> b) {
  if (b.size() >= 8 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G')
    return png_size(b);
  if (b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return pnm_size(b);
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return jpeg_size(b);
  return std::nullopt;
}

}  // namespace wren::formats
