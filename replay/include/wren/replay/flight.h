// A recorded flight folder and the pairing of camera frames with ToF frames.
//
//   FLIGHT/images/<t>.jpeg        camera frames, <t> = timestamp in ms (digits only)
//   FLIGHT/state_ToF.csv          8x8 ToF frames (formats/tof_csv.h)
//
//   Flight f = read_flight("flights/O0");   // camera frames sorted by time, each paired
//   f.tof[f.camera[i].tof_index]            // the ToF frame nearest camera frame i
//
// Pairing (pair_nearest_tof): the ToF frame whose timestamp is nearest the
// camera timestamp. Ties (a camera frame exactly between two ToF frames, or
// repeated ToF timestamps) go to the EARLIER ToF frame: it had already been
// measured when the image was taken, as on the drone. A camera frame before
// the first ToF frame gets the first, one after the last gets the last.
//
// Errors (one line naming the file): Error(io) when FLIGHT, FLIGHT/images or
// state_ToF.csv is missing; Error(invalid_data) for an entry of images/ that
// is not `<digits>.jpeg` / `<digits>.jpg` (hidden files are ignored), two
// images with the same timestamp, no image at all, and everything
// formats::read_tof_csv rejects. Images are not decoded here (decode_camera_frame).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "wren/perception/crop.h"
#include "wren/perception/tof_frame.h"

namespace wren::replay {

struct CameraFrame {
  int64_t timestamp_ms = 0;
  std::filesystem::path image;
  std::size_t tof_index = 0;  // into Flight::tof
};

struct Flight {
  std::filesystem::path dir;
  std::vector<CameraFrame> camera;  // increasing timestamp_ms
  std::vector<perception::ToFFrame> tof;
};

Flight read_flight(const std::filesystem::path& dir);

// The camera frames of an images/ folder, sorted by timestamp (numerically).
std::vector<CameraFrame> list_camera_frames(const std::filesystem::path& images_dir);

// tof_index of each camera frame as documented above; `tof` sorted by time, non-empty.
void pair_nearest_tof(std::span<CameraFrame> camera, const std::vector<perception::ToFFrame>& tof);

// A camera frame decoded (8-bit grayscale, camera size) and its network
// input cut by `crop`. Error(invalid_data) naming the file when it is not a
// decodable 8-bit grayscale image of crop.camera_width x camera_height.
struct DecodedFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> camera;  // row-major; empty unless keep_camera
  std::vector<uint8_t> input;   // crop.width x crop.height
};
void decode_camera_frame(const std::filesystem::path& image, const perception::CropParams& crop,
                         bool keep_camera, DecodedFrame& out);

}  // namespace wren::replay
