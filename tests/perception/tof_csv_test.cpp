#include "wren/formats/tof_csv.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace wren::formats {
namespace {

using perception::ToFFrame;
using perception::test::expect_error;
using perception::test::flight_tof;

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Two frames (t = 100, 167) of synthetic zones.
std::string two_frames() {
  std::string text;
  for (int t : {100, 167}) {
    text += std::to_string(t) + ",0,0\n";
    for (int z = 0; z < 64; ++z) text += std::to_string(1000 + z) + ",1,5\n";
  }
  return text;
}

// Replaces 1-based line `n` of `text`.
std::string with_line(const std::string& text, size_t n, const std::string& line) {
  auto lines = lines_of(text);
  lines.at(n - 1) = line;
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(ToFCsv, ReadsEveryFrameOfTheRecordedFlights) {
  for (const std::string flight : {"O0", "O9", "A0", "R0"}) {
    SCOPED_TRACE(flight);
    const auto path = flight_tof(flight);
    const std::vector<ToFFrame> frames = read_tof_csv(path);
    // Independent count and content check straight from the text.
    const auto lines = lines_of(read_all(path));
    ASSERT_EQ(lines.size() % 65, 0u);
    ASSERT_EQ(frames.size(), lines.size() / 65);
    size_t valid_text = 0;
    size_t valid_read = 0;
    for (size_t f = 0; f < frames.size(); ++f) {
      ASSERT_EQ(std::to_string(frames[f].timestamp_ms) + ",0,0", lines[f * 65]);
      for (size_t z = 0; z < 64; ++z) {
        const auto& zone = frames[f].zones[z];
        ASSERT_EQ(std::to_string(zone.distance_mm) + "," + std::to_string(zone.targets_detected) +
                      "," + std::to_string(zone.target_status),
                  lines[f * 65 + 1 + z]);
        const std::string& l = lines[f * 65 + 1 + z];
        const bool ok =
            (l.ends_with(",5") || l.ends_with(",9")) && l.find(",0,") == std::string::npos;
        valid_text += ok ? 1 : 0;
        valid_read += perception::zone_is_valid(zone) ? 1 : 0;
      }
    }
    EXPECT_EQ(valid_read, valid_text);
    std::printf("[ flight %s ] %zu ToF frames, %zu valid zones of %zu\n", flight.c_str(),
                frames.size(), valid_read, frames.size() * 64);
  }
}

TEST(ToFCsv, ParsesSyntheticFramesAndCrLf) {
  const auto frames = parse_tof_csv(two_frames(), "mem");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].timestamp_ms, 167);
  EXPECT_EQ(frames[1].zones[63].distance_mm, 1063);
  std::string crlf;
  for (const auto& l : lines_of(two_frames())) crlf += l + "\r\n";
  EXPECT_EQ(parse_tof_csv(crlf, "mem").size(), 2u);
  std::string no_final_newline = two_frames();
  no_final_newline.pop_back();
  EXPECT_EQ(parse_tof_csv(no_final_newline, "mem").size(), 2u);
}

TEST(ToFCsv, MalformedFilesNameTheLine) {
  const std::string good = two_frames();
  const auto parse = [](const std::string& text) {
    return [text] { parse_tof_csv(text, "f.csv"); };
  };
  // Truncated last frame: 100 zone lines of 128.
  const auto lines = lines_of(good);
  std::string truncated;
  for (size_t i = 0; i < 101; ++i) truncated += lines[i] + "\n";
  expect_error(parse(truncated), ErrorCode::invalid_data,
               {"f.csv:101:", "truncated frame 1", "header at line 66", "35 of 64"});
  expect_error(parse(with_line(good, 7, "12x,1,5")), ErrorCode::invalid_data,
               {"f.csv:7:", "'12x' is not an integer"});
  expect_error(parse(with_line(good, 7, "1e3,1,5")), ErrorCode::invalid_data, {"f.csv:7:"});
  expect_error(parse(with_line(good, 9, "12,1")), ErrorCode::invalid_data,
               {"f.csv:9:", "3 comma-separated fields, got 2"});
  expect_error(parse(with_line(good, 9, "12,1,5,7")), ErrorCode::invalid_data,
               {"f.csv:9:", "got more"});
  expect_error(parse(with_line(good, 9, "12,,5")), ErrorCode::invalid_data,
               {"f.csv:9:", "field 2"});
  expect_error(parse(""), ErrorCode::invalid_data, {"f.csv", "empty"});
  expect_error(parse(with_line(good, 30, "")), ErrorCode::invalid_data,
               {"f.csv:30:", "empty line"});
  expect_error(parse(with_line(good, 66, "167,1,0")), ErrorCode::invalid_data,
               {"f.csv:66:", "frame header"});
  expect_error(parse(with_line(good, 66, "99,0,0")), ErrorCode::invalid_data,
               {"f.csv:66:", "earlier"});
  expect_error(parse(with_line(good, 2, "100,1,256")), ErrorCode::invalid_data,
               {"f.csv:2:", "target_status 256"});
  expect_error(parse(with_line(good, 2, "40000,1,5")), ErrorCode::invalid_data,
               {"f.csv:2:", "distance_mm 40000"});
  expect_error(parse(with_line(good, 2, "99999999999999999999,1,5")), ErrorCode::invalid_data,
               {"f.csv:2:", "not an integer in range"});
  expect_error(parse(with_line(good, 2, std::string(200, '1'))), ErrorCode::invalid_data,
               {"f.csv:2:", "200 characters"});
}

TEST(ToFCsv, RandomCorruptionsParseOrFailCleanly) {
  const std::string good = two_frames();
  const std::string alphabet = "0123456789,-\n\r x";
  std::mt19937 rng(11);
  size_t rejected = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: text.erase(at, 1 + rng() % 8); break;
        default: {
          // Built by appends: GCC 12's -Wrestrict misfires on insert().
          std::string next(text, 0, at);
          next.push_back(alphabet[rng() % alphabet.size()]);
          next.append(text, at, std::string::npos);
          text.swap(next);
          break;
        }
      }
      if (text.empty()) text.push_back('x');
    }
    try {
      const auto frames = parse_tof_csv(text, "fuzz");
      EXPECT_FALSE(frames.empty());
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_data) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("fuzz", 0), 0u) << e.what();
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 1000u);  // most corruptions are caught
}

TEST(ToFCsv, MissingFileIsAnIoError) {
  expect_error([] { read_tof_csv("/nonexistent/state_ToF.csv"); }, ErrorCode::io,
               {"/nonexistent/state_ToF.csv"});
}

TEST(ToFCsv, NearestFrameInTime) {
  std::vector<ToFFrame> frames(4);
  const int64_t t[] = {10, 20, 20, 40};
  for (size_t i = 0; i < 4; ++i) frames[i].timestamp_ms = t[i];
  EXPECT_EQ(nearest_tof_frame(frames, 0), 0u);
  EXPECT_EQ(nearest_tof_frame(frames, 14), 0u);
  EXPECT_EQ(nearest_tof_frame(frames, 15), 0u);  // equidistant: the earlier
  EXPECT_EQ(nearest_tof_frame(frames, 16), 1u);
  EXPECT_EQ(nearest_tof_frame(frames, 20), 1u);  // repeated timestamp: the first
  EXPECT_EQ(nearest_tof_frame(frames, 30), 1u);
  EXPECT_EQ(nearest_tof_frame(frames, 31), 3u);
  EXPECT_EQ(nearest_tof_frame(frames, 1000), 3u);
  frames.pop_back();
  EXPECT_EQ(nearest_tof_frame(frames, 1000), 1u);
}

TEST(ToFCsv, NearestFrameOnARealFlight) {
  const auto frames = read_tof_csv(flight_tof("O0"));
  for (size_t i = 0; i < frames.size(); ++i) {
    const size_t j = nearest_tof_frame(frames, frames[i].timestamp_ms);
    EXPECT_EQ(frames[j].timestamp_ms, frames[i].timestamp_ms);
    EXPECT_LE(j, i);
    if (j > 0) {
      EXPECT_LT(frames[j - 1].timestamp_ms, frames[j].timestamp_ms);
    }
  }
}

}  // namespace
}  // namespace wren::formats
