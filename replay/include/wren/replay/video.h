// The annotated replay video: per camera frame, the camera image with the
// CNN's crop box, the 8x8 ToF map as a heat map (invalid zones crossed out,
// the chosen column x_dmax and the four d_C zones outlined), and for each
// mode the commands (yaw arrow, forward-speed bar, values as text).
//
// Written with OpenCV's VideoWriter as Motion-JPEG (MJPG) in an .avi, the
// codec every OpenCV build can write: FFmpeg's encoder when the build has
// the FFmpeg backend (Debian's 4.6 does), else OpenCV's built-in MJPEG
// writer (cv::CAP_OPENCV_MJPEG), whose frames FFmpeg decodes with DC errors
// in a few frames.
// Error(io) naming the file when none can.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "wren/perception/perceive.h"
#include "wren/replay/flight.h"
#include "wren/replay/frame_record.h"

namespace wren::replay {

struct VideoFrameInfo {
  std::string title;  // e.g. the flight's name
  std::size_t index = 0, count = 0;
};

class AnnotatedVideo {
 public:
  // `fps`: the video's frame rate (the flight's camera rate, for real time).
  AnnotatedVideo(const std::filesystem::path& file, double fps,
                 const perception::PerceptionParams& params,
                 const std::vector<perception::PerceptionMode>& modes);
  ~AnnotatedVideo();
  AnnotatedVideo(const AnnotatedVideo&) = delete;
  AnnotatedVideo& operator=(const AnnotatedVideo&) = delete;

  // `frame` must hold the camera image (decoded with keep_camera).
  void add(const DecodedFrame& frame, const perception::ToFFrame& tof, const FrameRecord& record,
           const VideoFrameInfo& info);
  // Flushes and closes; Error(io) when the writer failed.
  void close();

  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wren::replay
