#include "wren/replay/flight.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <string>

#include "wren/base/error.h"
#include "wren/formats/image.h"
#include "wren/formats/tof_csv.h"

namespace wren::replay {

namespace fs = std::filesystem;

namespace {

bool is_jpeg_extension(const std::string& ext) {
  std::string lower = ext;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower == ".jpeg" || lower == ".jpg";
}

// The timestamp of `<digits>.jpeg`; Error(invalid_data) naming the file otherwise.
int64_t image_timestamp_ms(const fs::path& file) {
  const std::string stem = file.stem().string();
  int64_t t = 0;
  const char* end = stem.data() + stem.size();
  const bool digits = !stem.empty() && std::all_of(stem.begin(), stem.end(),
                                                   [](char c) { return c >= '0' && c <= '9'; });
  const auto [ptr, ec] = std::from_chars(stem.data(), end, t);
  if (!is_jpeg_extension(file.extension().string()) || !digits || ec != std::errc() || ptr != end) {
    fail(ErrorCode::invalid_data,
         "{}: expected a camera image named <timestamp_ms>.jpeg (digits only)", file.string());
  }
  return t;
}

}  // namespace

std::vector<CameraFrame> list_camera_frames(const fs::path& images_dir) {
  std::error_code ec;
  if (!fs::is_directory(images_dir, ec)) {
    fail(ErrorCode::io, "{}: no such folder (a flight holds images/<t>.jpeg)", images_dir.string());
  }
  std::vector<CameraFrame> frames;
  fs::directory_iterator it(images_dir, ec);
  if (ec) fail(ErrorCode::io, "{}: cannot list the folder: {}", images_dir.string(), ec.message());
  for (const fs::directory_entry& entry : it) {
    const fs::path& p = entry.path();
    if (p.filename().string().starts_with('.')) continue;
    CameraFrame f;
    f.timestamp_ms = image_timestamp_ms(p);
    f.image = p;
    frames.push_back(std::move(f));
  }
  if (frames.empty())
    fail(ErrorCode::invalid_data, "{}: no camera image (<t>.jpeg)", images_dir.string());
  std::sort(frames.begin(), frames.end(), [](const CameraFrame& a, const CameraFrame& b) {
    return a.timestamp_ms != b.timestamp_ms ? a.timestamp_ms < b.timestamp_ms : a.image < b.image;
  });
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].timestamp_ms == frames[i - 1].timestamp_ms) {
      fail(ErrorCode::invalid_data, "{}: same timestamp {} ms as {}", frames[i].image.string(),
           frames[i].timestamp_ms, frames[i - 1].image.filename().string());
    }
  }
  return frames;
}

void pair_nearest_tof(std::span<CameraFrame> camera, const std::vector<perception::ToFFrame>& tof) {
  WREN_ASSERT(!tof.empty());
  // nearest_tof_frame resolves ties to the earliest frame, as documented in flight.h.
  for (CameraFrame& f : camera) f.tof_index = formats::nearest_tof_frame(tof, f.timestamp_ms);
}

Flight read_flight(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(ErrorCode::io, "{}: no such flight folder", dir.string());
  Flight flight;
  flight.dir = dir;
  const fs::path tof_file = dir / "state_ToF.csv";
  if (!fs::is_regular_file(tof_file, ec)) {
    fail(ErrorCode::io, "{}: no such file (a flight holds the ToF log state_ToF.csv)",
         tof_file.string());
  }
  flight.camera = list_camera_frames(dir / "images");
  flight.tof = formats::read_tof_csv(tof_file);
  if (flight.tof.empty()) fail(ErrorCode::invalid_data, "{}: no ToF frame", tof_file.string());
  pair_nearest_tof(flight.camera, flight.tof);
  return flight;
}

void decode_camera_frame(const fs::path& image, const perception::CropParams& crop,
                         bool keep_camera, DecodedFrame& out) {
  formats::GrayImage img = formats::load_gray_image(image);
  if (img.width != crop.camera_width || img.height != crop.camera_height) {
    fail(ErrorCode::invalid_data, "{}: camera image is {}x{}, expected {}x{}", image.string(),
         img.width, img.height, crop.camera_width, crop.camera_height);
  }
  out.width = img.width;
  out.height = img.height;
  out.input.resize(static_cast<std::size_t>(crop.width) * static_cast<std::size_t>(crop.height));
  perception::crop_camera_frame(img.pixels, img.width, img.height, crop, out.input);
  if (keep_camera) {
    out.camera = std::move(img.pixels);
  } else {
    out.camera.clear();
  }
}

}  // namespace wren::replay
