// Flight folder reading, camera/ToF pairing and camera frame decoding.
#include "wren/replay/flight.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "expect_error.h"
#include "replay_test_support.h"
#include "wren/replay/decode_pipeline.h"

namespace wren::replay_test {
namespace {

using wren::test::expect_error;

using replay::CameraFrame;

std::vector<perception::ToFFrame> tof_at(const std::vector<int64_t>& times) {
  std::vector<perception::ToFFrame> frames(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) frames[i].timestamp_ms = times[i];
  return frames;
}

std::vector<std::size_t> pair(const std::vector<int64_t>& camera, const std::vector<int64_t>& tof) {
  std::vector<CameraFrame> cam(camera.size());
  for (std::size_t i = 0; i < camera.size(); ++i) cam[i].timestamp_ms = camera[i];
  replay::pair_nearest_tof(cam, tof_at(tof));
  std::vector<std::size_t> idx;
  for (const CameraFrame& c : cam) idx.push_back(c.tof_index);
  return idx;
}

TEST(Pairing, NearestInTime) {
  EXPECT_EQ(pair({140, 160, 200, 201, 299}, {100, 200, 300}),
            (std::vector<std::size_t>{0, 1, 1, 1, 2}));
}

TEST(Pairing, TiesGoToTheEarlierToFFrame) {
  EXPECT_EQ(pair({150, 250}, {100, 200, 300}), (std::vector<std::size_t>{0, 1}));
  // Repeated ToF timestamps: the first of them.
  EXPECT_EQ(pair({200, 240, 260}, {100, 200, 200, 300}), (std::vector<std::size_t>{1, 1, 3}));
}

TEST(Pairing, BeforeTheFirstAndAfterTheLastToFFrame) {
  EXPECT_EQ(pair({0, 99, 301, 100000}, {100, 200, 300}), (std::vector<std::size_t>{0, 0, 2, 2}));
  EXPECT_EQ(pair({-5, 7, 50}, {7}), (std::vector<std::size_t>{0, 0, 0}));
  EXPECT_EQ(pair({400}, {100, 300, 300}), (std::vector<std::size_t>{1}));
}

// An independent brute-force pairing: minimal |Δt|, earliest index on ties.
std::size_t brute_nearest(const std::vector<perception::ToFFrame>& tof, int64_t t) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < tof.size(); ++i) {
    if (std::llabs(tof[i].timestamp_ms - t) < std::llabs(tof[best].timestamp_ms - t)) best = i;
  }
  return best;
}

TEST(Flights, EveryImageListedInTimeOrderAndPairedWithTheNearestToFFrame) {
  for (const std::string& name : flight_names()) {
    SCOPED_TRACE(name);
    const fs::path dir = flight_dir(name);
    std::vector<int64_t> stems;
    for (const auto& e : fs::directory_iterator(dir / "images"))
      stems.push_back(std::stoll(e.path().stem().string()));
    std::sort(stems.begin(), stems.end());
    const replay::Flight f = replay::read_flight(dir);
    ASSERT_EQ(f.camera.size(), stems.size());
    ASSERT_FALSE(f.tof.empty());
    for (std::size_t i = 0; i < stems.size(); ++i) {
      EXPECT_EQ(f.camera[i].timestamp_ms, stems[i]);
      EXPECT_EQ(f.camera[i].image.filename().string(), std::to_string(stems[i]) + ".jpeg");
      EXPECT_EQ(f.camera[i].tof_index, brute_nearest(f.tof, stems[i]))
          << "camera frame " << stems[i];
    }
  }
}

// A synthetic flight: `images` files (contents: a copy of a real frame) and
// a ToF log of one frame with all zones invalid.
void make_flight(const fs::path& dir, const std::vector<std::string>& images,
                 bool with_tof = true) {
  fs::create_directories(dir / "images");
  const fs::path real = replay::read_flight(flight_dir("O0")).camera.front().image;
  for (const std::string& n : images) fs::copy_file(real, dir / "images" / n);
  if (with_tof) {
    std::string csv = "100,0,0\n";
    for (int z = 0; z < 64; ++z) csv += "4000,0,255\n";
    write_text(dir / "state_ToF.csv", csv);
  }
}

TEST(Flights, ImagesAreSortedNumericallyNotByName) {
  ScratchDir tmp("sort");
  make_flight(tmp.path(), {"1000.jpeg", "95.jpeg", "900.jpeg"});
  const replay::Flight f = replay::read_flight(tmp.path());
  ASSERT_EQ(f.camera.size(), 3u);
  EXPECT_EQ(f.camera[0].timestamp_ms, 95);
  EXPECT_EQ(f.camera[1].timestamp_ms, 900);
  EXPECT_EQ(f.camera[2].timestamp_ms, 1000);
}

TEST(FlightErrors, MissingFolderImagesOrToFLog) {
  ScratchDir tmp("missing");
  expect_error([&] { replay::read_flight(tmp.path() / "nope"); }, ErrorCode::io, "nope");
  make_flight(tmp.path() / "a", {"1.jpeg"}, /*with_tof=*/false);
  expect_error([&] { replay::read_flight(tmp.path() / "a"); }, ErrorCode::io, "state_ToF.csv");
  fs::create_directories(tmp.path() / "b");
  write_text(tmp.path() / "b" / "state_ToF.csv", "");
  expect_error([&] { replay::read_flight(tmp.path() / "b"); }, ErrorCode::io, "images");
  make_flight(tmp.path() / "c", {});
  expect_error([&] { replay::read_flight(tmp.path() / "c"); }, ErrorCode::invalid_data, "images");
}

TEST(FlightErrors, NonNumericOrDuplicateImageNames) {
  for (const std::string bad :
       {"abc.jpeg", "12a.jpeg", "-5.jpeg", "1.5.jpeg", "77.png", "99999999999999999999.jpeg"}) {
    SCOPED_TRACE(bad);
    ScratchDir tmp("names");
    make_flight(tmp.path(), {"10.jpeg", bad});
    expect_error([&] { replay::read_flight(tmp.path()); }, ErrorCode::invalid_data, bad);
  }
  ScratchDir tmp("dup");
  make_flight(tmp.path(), {"0100.jpeg", "100.jpeg"});
  expect_error([&] { replay::read_flight(tmp.path()); }, ErrorCode::invalid_data, "100.jpeg");
  // Hidden files are ignored.
  ScratchDir hidden("hidden");
  make_flight(hidden.path(), {"10.jpeg", ".DS_Store"});
  EXPECT_EQ(replay::read_flight(hidden.path()).camera.size(), 1u);
}

TEST(FlightErrors, MalformedToFLogNamesTheFile) {
  ScratchDir tmp("tof");
  make_flight(tmp.path(), {"10.jpeg"});
  write_text(tmp.path() / "state_ToF.csv", "100,0,0\n4000,0\n");
  expect_error([&] { replay::read_flight(tmp.path()); }, ErrorCode::invalid_data, "state_ToF.csv");
}

TEST(FlightErrors, UnreadableOrWrongSizeJpeg) {
  ScratchDir tmp("jpeg");
  const perception::CropParams crop;
  replay::DecodedFrame out;
  write_text(tmp.path() / "5.jpeg", "not a jpeg at all");
  expect_error([&] { replay::decode_camera_frame(tmp.path() / "5.jpeg", crop, false, out); },
               ErrorCode::invalid_data, "5.jpeg");
  cv::imwrite((tmp.path() / "6.jpeg").string(), cv::Mat(100, 120, CV_8UC1, cv::Scalar(7)));
  expect_error([&] { replay::decode_camera_frame(tmp.path() / "6.jpeg", crop, false, out); },
               ErrorCode::invalid_data, "6.jpeg");
  cv::imwrite((tmp.path() / "7.jpeg").string(), cv::Mat(244, 324, CV_8UC3, cv::Scalar(7, 8, 9)));
  expect_error([&] { replay::decode_camera_frame(tmp.path() / "7.jpeg", crop, false, out); },
               ErrorCode::invalid_data, "7.jpeg");
}

// Frames come out in order with the same bytes for any number of workers and
// depth; a broken frame's error surfaces exactly at that frame.
TEST(DecodePipeline, OrderAndErrorsIndependentOfWorkers) {
  const replay::Flight f = replay::read_flight(flight_dir("R0"));
  std::vector<CameraFrame> frames(f.camera.begin(), f.camera.begin() + 40);
  ScratchDir tmp("pipe");
  write_text(tmp.path() / "bad.jpeg", "garbage");
  frames[23].image = tmp.path() / "bad.jpeg";
  std::vector<std::vector<uint8_t>> expected;
  for (const auto& [workers, depth] :
       std::vector<std::pair<int, std::size_t>>{{0, 1}, {1, 1}, {1, 8}, {3, 2}, {3, 16}}) {
    SCOPED_TRACE(testing::Message() << workers << " workers, depth " << depth);
    replay::DecodePipeline pipe(frames, perception::CropParams{},
                                {.workers = workers, .depth = depth});
    for (std::size_t i = 0; i < 23; ++i) {
      const replay::DecodedFrame& d = pipe.next();
      if (expected.size() <= i) {
        replay::DecodedFrame ref;
        replay::decode_camera_frame(frames[i].image, perception::CropParams{}, false, ref);
        expected.push_back(ref.input);
      }
      ASSERT_EQ(d.input, expected[i]) << "frame " << i;
    }
    expect_error([&] { pipe.next(); }, ErrorCode::invalid_data, "bad.jpeg");
  }
}

TEST(Decode, CropIsTheWindowAtRow44Column62) {
  const replay::Flight f = replay::read_flight(flight_dir("O0"));
  replay::DecodedFrame d;
  replay::decode_camera_frame(f.camera[3].image, perception::CropParams{}, true, d);
  const cv::Mat m = cv::imread(f.camera[3].image.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.rows, 244);
  ASSERT_EQ(m.cols, 324);
  ASSERT_EQ(d.input.size(), 200u * 200u);
  ASSERT_EQ(d.camera.size(), 324u * 244u);
  for (int r = 0; r < 200; ++r) {
    for (int c = 0; c < 200; ++c) {
      ASSERT_EQ(d.input[static_cast<std::size_t>(r * 200 + c)], m.at<uint8_t>(44 + r, 62 + c))
          << r << "," << c;
    }
  }
}

}  // namespace
}  // namespace wren::replay_test
