// Shared helpers of the replay tests: the flight data, temporary folders,
// one NEMO plan compiled in-process for the whole test binary.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wren/base/data_path.h"
#include "wren/base/error.h"

namespace wren::replay_test {

namespace fs = std::filesystem;

inline const std::vector<std::string>& flight_names() {
  static const std::vector<std::string> names{"O0", "O9", "A0", "R0"};
  return names;
}

// The flight folder; fails the test (never skips) when the data is absent.
inline fs::path flight_dir(const std::string& name) {
  try {
    return find_data(fs::path("data/flights") / name);
  } catch (const Error& e) {
    ADD_FAILURE() << "flight data missing (set WREN_DATA_DIR to the shared data root): "
                  << e.what();
    throw;
  }
}

// A fresh empty folder, removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("wren-replay-" + tag + "-" + std::to_string(rd()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

}  // namespace wren::replay_test
