#include "wren/replay/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>

namespace wren::replay {

ProgressBar::ProgressBar(std::FILE* stream, std::string label, std::size_t total)
    : stream_(stream),
      label_(std::move(label)),
      total_(std::max<std::size_t>(total, 1)),
      tty_(isatty(fileno(stream)) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::draw(std::size_t done) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fps = s > 0.05 ? static_cast<double>(done) / s : 0;
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / total_);
    fmt::print(stream_, "\r{} [{}{}] {}/{} frames  {:.0f} frames/s ", label_,
               std::string(filled, '#'), std::string(kWidth - filled, '.'), done, total_, fps);
  } else {
    fmt::print(stream_, "{}: {}/{} frames ({:.0f} frames/s)\n", label_, done, total_, fps);
  }
  std::fflush(stream_);
  drawn_ = true;
}

void ProgressBar::update(std::size_t done) {
  if (tty_) {
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(done);
    return;
  }
  if (done >= next_line_ || done == total_) {
    draw(done);
    next_line_ = done + std::max<std::size_t>(total_ / 10, 1);
  }
}

void ProgressBar::finish() {
  if (tty_ && drawn_) {
    fmt::print(stream_, "\n");
    std::fflush(stream_);
  }
  drawn_ = false;
}

}  // namespace wren::replay
