#include "wren/perception/crop.h"

#include <gtest/gtest.h>

#include <vector>

#include "test_support.h"

namespace wren::perception {
namespace {

std::vector<uint8_t> pattern(int width, int height) {
  std::vector<uint8_t> px(static_cast<size_t>(width * height));
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) px[static_cast<size_t>(r * width + c)] = (r * 7 + c * 3) & 255;
  }
  return px;
}

TEST(Crop, CutsTheWindowAtRow44Column62) {
  const auto in = pattern(324, 244);
  std::vector<uint8_t> out(200 * 200);
  crop_camera_frame(in, 324, 244, CropParams{}, out);
  for (int r = 0; r < 200; ++r) {
    for (int c = 0; c < 200; ++c) {
      ASSERT_EQ(out[static_cast<size_t>(r * 200 + c)],
                in[static_cast<size_t>((r + 44) * 324 + c + 62)])
          << "at (" << r << ", " << c << ")";
    }
  }
}

TEST(Crop, PassesA200x200FrameThrough) {
  const auto in = pattern(200, 200);
  std::vector<uint8_t> out(200 * 200);
  crop_camera_frame(in, 200, 200, CropParams{}, out);
  EXPECT_EQ(out, in);
}

TEST(Crop, RejectsOtherSizesNamingExpectedAndActual) {
  const auto in = pattern(100, 80);
  std::vector<uint8_t> out(200 * 200);
  test::expect_error([&] { crop_camera_frame(in, 100, 80, CropParams{}, out); },
                     ErrorCode::invalid_data, {"324x244", "200x200", "got 100x80"});
  const auto short_buffer = pattern(324, 243);
  test::expect_error([&] { crop_camera_frame(short_buffer, 324, 244, CropParams{}, out); },
                     ErrorCode::invalid_data, {"79056 bytes", "got 78732"});
}

TEST(Crop, ValidatesTheWindow) {
  EXPECT_NO_THROW(validate_crop(CropParams{}));
  CropParams p;
  p.left = 125;  // 125 + 200 > 324
  test::expect_error([&] { validate_crop(p); }, ErrorCode::invalid_config,
                     {"column 125", "324x244"});
  p = CropParams{};
  p.top = -1;
  test::expect_error([&] { validate_crop(p); }, ErrorCode::invalid_config, {"row -1"});
}

}  // namespace
}  // namespace wren::perception
