// Truncated, bit-flipped, oversized and empty image files: Error(invalid_data)
// on one line (Error(io) only for a missing file).
#include "wren/formats/image.h"

#include <gtest/gtest.h>

#include <string>

#include "hostile_support.h"
#include "valid_inputs.h"

namespace wren::hostile {
namespace {

void load(const std::vector<uint8_t>& b) {
  (void)formats::load_gray_image(write_temp("image.img", b));
}

TEST(HostileImage, TheGraySeedsLoad) {
  for (const auto& seed : fuzz::seed_files("image", source_dir())) {
    if (seed.name.starts_with("gray")) {
      EXPECT_FALSE(failure_of([&] { load(seed.bytes); }).has_value()) << seed.name;
    }
  }
}

TEST(HostileImage, EmptyAndMissingFiles) {
  test::expect_error([] { load({}); }, ErrorCode::invalid_data, "image.img");
  test::expect_error([] { (void)formats::load_gray_image("/nonexistent/wren/frame.png"); },
                     ErrorCode::io, "frame.png");
}

TEST(HostileImage, ColourIsInvalidData) {
  for (const auto& seed : fuzz::seed_files("image", source_dir())) {
    if (seed.name == "colour.png")
      test::expect_error([&] { load(seed.bytes); }, ErrorCode::invalid_data, "grayscale");
  }
}

TEST(HostileImage, TruncationsAndBitFlipsAreInvalidDataOrAccepted) {
  for (const auto& seed : fuzz::seed_files("image", source_dir())) {
    int rejected = 0;
    for (const auto& cut : truncations(seed.bytes, 50)) {
      const auto f = failure_of([&] { load(cut); });
      if (!f) continue;  // some decoders fill a cut-off tail with zeros
      ++rejected;
      EXPECT_EQ(f->code, ErrorCode::invalid_data) << seed.name << ": " << f->message;
      EXPECT_TRUE(one_line(f->message)) << f->message;
    }
    EXPECT_GT(rejected, 0) << seed.name;  // at least the header cuts
    (void)flips_rejected(seed.bytes, 100, {ErrorCode::invalid_data}, load);
  }
}

TEST(HostileImage, OversizedHeaderIsInvalidData) {
  // A PGM header asking for 2^20 x 2^20 pixels (OpenCV's own limit is 2^30 pixels) with 1 byte of
  // data.
  test::expect_error([] { load(bytes_of("P5\n1048576 1048576\n255\n\x01")); },
                     ErrorCode::invalid_data, {});
  test::expect_error([] { load(bytes_of("P5\n4294967296 2\n255\n\x01")); }, ErrorCode::invalid_data,
                     {});
  // Below OpenCV's limit but far above any camera: refused before decoding, by the header.
  test::expect_error([] { load(bytes_of("P5\n# comment\n30000 30000\n255\n\x01")); },
                     ErrorCode::invalid_data, "30000x30000");
}

TEST(HostileImage, OversizedPngAndJpegHeadersAreInvalidData) {
  // PNG signature + IHDR declaring 40000 x 40000, nothing after it.
  std::vector<uint8_t> png = {0x89, 'P', 'N',  'G',  0x0D, 0x0A, 0x1A, 0x0A, 0,    0,
                              0,    13,  'I',  'H',  'D',  'R',  0,    0,    0x9C, 0x40,
                              0,    0,   0x9C, 0x40, 8,    0,    0,    0,    0};
  test::expect_error([&] { load(png); }, ErrorCode::invalid_data, "40000x40000");
  // SOI, an APP0 segment, then SOF0 declaring 65535 x 65535.
  std::vector<uint8_t> jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 0,    4,    0, 0, 0xFF, 0xC0, 0,
                               11,   8,    0xFF, 0xFF, 0xFF, 0xFF, 1, 1, 0x11, 0};
  test::expect_error([&] { load(jpeg); }, ErrorCode::invalid_data, "65535x65535");
  // Zero-sized and headerless images.
  png[18] = png[19] = 0;
  test::expect_error([&] { load(png); }, ErrorCode::invalid_data, "0x40000");
  test::expect_error([] { load(bytes_of("GIF89a")); }, ErrorCode::invalid_data, "not a PGM");
}

}  // namespace
}  // namespace wren::hostile
