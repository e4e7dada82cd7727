// Progress of a replay on a terminal: a bar redrawn in place (at most ~10
// times a second) when the stream is a TTY, else a counter line every 10% of
// the frames, so that logs stay short. finish() ends the bar's line.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>

namespace wren::replay {

class ProgressBar {
 public:
  ProgressBar(std::FILE* stream, std::string label, std::size_t total);
  void update(std::size_t done);
  void finish();

 private:
  void draw(std::size_t done);

  std::FILE* stream_;
  std::string label_;
  std::size_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::size_t next_line_ = 0;
  bool drawn_ = false;
};

}  // namespace wren::replay
