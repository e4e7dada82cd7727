#include "wren/formats/tof_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <fstream>
#include <iterator>
#include <string>

#include "wren/base/error.h"

namespace wren::formats {

namespace {

using perception::kToFZones;
using perception::ToFFrame;

// Splits `line` into exactly three comma-separated integers.
template <typename T>
std::array<T, 3> parse_fields(std::string_view line, std::string_view origin, size_t line_no) {
  std::array<T, 3> values{};
  size_t field = 0;
  size_t pos = 0;
  while (true) {
    const size_t comma = line.find(',', pos);
    const std::string_view text =
        line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    if (field >= 3) {
      fail(ErrorCode::invalid_data, "{}:{}: expected 3 comma-separated fields, got more", origin,
           line_no);
    }
    T value{};
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || ec != std::errc{} || end != text.data() + text.size()) {
      fail(ErrorCode::invalid_data, "{}:{}: field {} '{}' is not an integer{}", origin, line_no,
           field + 1, text, ec == std::errc::result_out_of_range ? " in range" : "");
    }
    values[field++] = value;
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (field != 3) {
    fail(ErrorCode::invalid_data, "{}:{}: expected 3 comma-separated fields, got {}", origin,
         line_no, field);
  }
  return values;
}

void check_range(int64_t value, int64_t lo, int64_t hi, const char* what, std::string_view origin,
                 size_t line_no) {
  if (value < lo || value > hi) {
    fail(ErrorCode::invalid_data, "{}:{}: {} {} outside [{}, {}]", origin, line_no, what, value, lo,
         hi);
  }
}

}  // namespace

std::vector<ToFFrame> parse_tof_csv(std::string_view text, std::string_view origin) {
  if (text.size() > kToFMaxFileBytes) {
    fail(ErrorCode::invalid_data, "{}: {} bytes exceeds the ToF file limit of {} bytes", origin,
         text.size(), kToFMaxFileBytes);
  }
  std::vector<ToFFrame> frames;
  frames.reserve(text.size() / (kToFLinesPerFrame * 8) + 1);  // lines are ≥ 6 bytes
  size_t line_no = 0;
  size_t pos = 0;
  int zone = kToFZones;  // kToFZones: the next line is a header
  size_t header_line = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > kToFMaxLineChars) {
      fail(ErrorCode::invalid_data, "{}:{}: line of {} characters, at most {} expected", origin,
           line_no, line.size(), kToFMaxLineChars);
    }
    if (line.empty()) {
      fail(ErrorCode::invalid_data, "{}:{}: empty line, expected {}", origin, line_no,
           zone == kToFZones ? "a frame header 't,0,0'" : "a zone 'distance_mm,targets,status'");
    }
    if (zone == kToFZones) {
      const auto h = parse_fields<int64_t>(line, origin, line_no);
      if (h[1] != 0 || h[2] != 0) {
        fail(ErrorCode::invalid_data, "{}:{}: expected a frame header 't,0,0', got '{}'", origin,
             line_no, line);
      }
      check_range(h[0], 0, INT64_MAX, "timestamp", origin, line_no);
      if (!frames.empty() && h[0] < frames.back().timestamp_ms) {
        fail(ErrorCode::invalid_data,
             "{}:{}: timestamp {} ms is earlier than the previous frame's {}", origin, line_no,
             h[0], frames.back().timestamp_ms);
      }
      frames.emplace_back().timestamp_ms = h[0];
      header_line = line_no;
      zone = 0;
      continue;
    }
    const auto z = parse_fields<int64_t>(line, origin, line_no);
    check_range(z[0], -32768, 32767, "distance_mm", origin, line_no);
    check_range(z[1], 0, 255, "targets_detected", origin, line_no);
    check_range(z[2], 0, 255, "target_status", origin, line_no);
    auto& out = frames.back().zones[static_cast<size_t>(zone)];
    out.distance_mm = static_cast<int32_t>(z[0]);
    out.targets_detected = static_cast<uint8_t>(z[1]);
    out.target_status = static_cast<uint8_t>(z[2]);
    ++zone;
  }
  if (frames.empty()) fail(ErrorCode::invalid_data, "{}: no ToF frames (empty file)", origin);
  if (zone != kToFZones) {
    fail(ErrorCode::invalid_data,
         "{}:{}: truncated frame {} (header at line {}): {} of {} zone lines", origin, line_no,
         frames.size() - 1, header_line, zone, kToFZones);
  }
  return frames;
}

std::vector<ToFFrame> read_tof_csv(const std::filesystem::path& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) fail(ErrorCode::io, "{}: cannot read ToF file: {}", path.string(), ec.message());
  if (bytes > kToFMaxFileBytes) {
    fail(ErrorCode::invalid_data, "{}: {} bytes exceeds the ToF file limit of {} bytes",
         path.string(), bytes, kToFMaxFileBytes);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(ErrorCode::io, "{}: cannot open ToF file", path.string());
  std::string text(static_cast<size_t>(bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  if (in.gcount() != static_cast<std::streamsize>(bytes)) {
    fail(ErrorCode::io, "{}: short read ({} of {} bytes)", path.string(), in.gcount(), bytes);
  }
  return parse_tof_csv(text, path.string());
}

size_t nearest_tof_frame(const std::vector<ToFFrame>& frames, int64_t timestamp_ms) {
  WREN_ASSERT(!frames.empty());
  const auto later =
      std::lower_bound(frames.begin(), frames.end(), timestamp_ms,
                       [](const ToFFrame& f, int64_t t) { return f.timestamp_ms < t; });
  if (later == frames.begin()) return 0;
  if (later == frames.end()) {
    // Earliest of a run of equal last timestamps.
    const int64_t last = frames.back().timestamp_ms;
    const auto first_last =
        std::lower_bound(frames.begin(), frames.end(), last,
                         [](const ToFFrame& f, int64_t t) { return f.timestamp_ms < t; });
    return static_cast<size_t>(first_last - frames.begin());
  }
  const auto before = std::prev(later);
  const int64_t before_gap = timestamp_ms - before->timestamp_ms;
  const int64_t later_gap = later->timestamp_ms - timestamp_ms;
  if (later_gap < before_gap) return static_cast<size_t>(later - frames.begin());
  const auto first_before =
      std::lower_bound(frames.begin(), frames.end(), before->timestamp_ms,
                       [](const ToFFrame& f, int64_t t) { return f.timestamp_ms < t; });
  return static_cast<size_t>(first_before - frames.begin());
}

}  // namespace wren::formats
