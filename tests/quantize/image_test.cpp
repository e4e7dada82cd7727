// Grayscale image loading and folder listing.
#include "wren/formats/image.h"

#include <gtest/gtest.h>

#include <fstream>

#include "expect_error.h"
#include "test_data.h"
#include "wren/base/error.h"

namespace wren::formats {
namespace {

TEST(Image, LoadsPgmAndJpeg) {
  const auto pgm = load_gray_image(test::data_dir("data/himax-frames") / "frame_1.pgm");
  EXPECT_EQ(pgm.width, 200);
  EXPECT_EQ(pgm.height, 200);
  EXPECT_EQ(pgm.pixels.size(), 200u * 200u);
  const auto frames = list_image_files(test::data_dir("data/flights/O0/images"));
  const auto camera = load_gray_image(frames.front());
  EXPECT_EQ(camera.width, 324);
  EXPECT_EQ(camera.height, 244);
}

TEST(Image, NetworkInputIsTheAiDeckCrop) {
  const auto frames = list_image_files(test::data_dir("data/flights/O0/images"));
  const auto camera = load_gray_image(frames.front());
  const auto in = load_network_input(frames.front(), perception::CropParams{});
  ASSERT_EQ(in.width, 200);
  ASSERT_EQ(in.height, 200);
  for (int y : {0, 77, 199})
    for (int x : {0, 123, 199}) {
      EXPECT_EQ(in.pixels[static_cast<std::size_t>(y * 200 + x)],
                camera.pixels[static_cast<std::size_t>((y + 44) * 324 + x + 62)]);
    }
}

TEST(Image, ListingIsSortedAndFiltered) {
  const auto files = list_image_files(test::calibration_dir());
  EXPECT_EQ(files.size(), 49u);
  EXPECT_TRUE(std::is_sorted(files.begin(), files.end()));
}

TEST(Image, BadFilesAreOneLineErrorsNamingTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "wren_image_test";
  std::filesystem::create_directories(dir);
  const auto bogus = dir / "bogus.png";
  std::ofstream(bogus) << "not an image";
  test::expect_error([&] { (void)load_gray_image(bogus); }, ErrorCode::invalid_data, "bogus.png");
  test::expect_error([&] { (void)load_gray_image(dir / "missing.pgm"); }, ErrorCode::io,
                     "missing.pgm");
  // 200x200 is fine, other sizes are not.
  perception::CropParams crop;
  crop.camera_width = 320;
  test::expect_error(
      [&] {
        (void)load_network_input(
            test::data_dir("data/flights/O0/images") /
                list_image_files(test::data_dir("data/flights/O0/images")).front().filename(),
            crop);
      },
      ErrorCode::invalid_data, "324x244");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace wren::formats
