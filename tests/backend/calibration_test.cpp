// Re-computes every prediction of models/targets/gap8_calibration.md from the
// cycle model: the table's "model" and "error" columns must be what the
// current model and target description give.
#include "calibration.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace wren::testing {
namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  std::getline(s, cell, '|');  // before the first bar
  while (std::getline(s, cell, '|')) {
    const auto b = cell.find_first_not_of(' ');
    const auto e = cell.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

std::string strip(std::string s, const std::string& chars) {
  std::string out;
  for (char c : s) {
    if (chars.find(c) == std::string::npos) out += c;
  }
  return out;
}

int decimals(const std::string& number) {
  const auto dot = number.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(number.size() - dot - 1);
}

TEST(Calibration, TableMatchesTheModel) {
  const auto path =
      std::filesystem::path(WREN_TEST_SOURCE_DIR) / "models/targets/gap8_calibration.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const backend::Target target = backend::load_default_target();
  int rows = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::vector<std::string> c = cells(line);
    // | `id` | measurement | source | measured | model | error |
    ASSERT_GE(c.size(), 6u) << line;
    const std::string id = strip(c[0], "`");
    const std::string measured_text = strip(c[3], ", ≤~");
    const std::string model_text = strip(c[4], ",");
    const double measured = std::stod(measured_text);
    const double predicted = predict(id, target);
    EXPECT_EQ(fmt::format("{:.{}f}", predicted, decimals(model_text)), model_text) << id;
    const double error_pct = (predicted - measured) / measured * 100;
    EXPECT_EQ(fmt::format("{:+.1f}%", error_pct), c[5]) << id;
    ++rows;
  }
  EXPECT_EQ(rows, 5);
}

}  // namespace
}  // namespace wren::testing
