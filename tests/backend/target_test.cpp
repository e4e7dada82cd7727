#include "wren/backend/target.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "expect_error.h"
#include "wren/base/error.h"

namespace wren::backend {
namespace {

std::string default_text() {
  std::ifstream in(std::filesystem::path(WREN_TEST_SOURCE_DIR) / "models/targets/gap8.toml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces the first line starting with `key =` by `replacement` (or drops it).
std::string with_line(std::string text, const std::string& key, const std::string& replacement) {
  const std::size_t at = text.find("\n" + key + " =");
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + replacement + text.substr(end);
}

TEST(Target, DefaultDescriptionLoads) {
  const Target t = load_default_target();
  EXPECT_EQ(t.name, "gap8");
  EXPECT_EQ(t.cores, 8);
  EXPECT_DOUBLE_EQ(t.cluster_hz, 175e6);
  EXPECT_DOUBLE_EQ(t.fc_hz, 250e6);
  EXPECT_EQ(t.l1_bytes, 64000u);
  // docs/target-gap8.md: 64000 - 3500 - 7 * 3400.
  EXPECT_EQ(t.l1_budget_bytes, 64000u - 3500u - 7u * 3400u);
  EXPECT_EQ(t.l2_bytes, 512u * 1024u);
  EXPECT_LT(t.l2_reserved_bytes, t.l2_bytes);
  EXPECT_EQ(t.l3_bytes, 8u * 1024u * 1024u);
  EXPECT_GT(t.l2_l1.bytes_per_cycle, t.l3_l2.bytes_per_cycle);
  EXPECT_FALSE(t.toml_text.empty());
}

TEST(Target, MissingKeyNamesFileAndKey) {
  const std::string text = with_line(default_text(), "block_step_cycles", "");
  try {
    parse_target(text, "my.toml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_config);
    EXPECT_NE(std::string(e.what()).find("my.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cost.block_step_cycles"), std::string::npos) << e.what();
  }
}

// Terms added after gap8.toml was fitted default to what the model charged
// before them, so the default target (and its plans) need not name them.
TEST(Target, LaterTermsDefaultToTheEarlierModel) {
  const Target t = load_default_target();
  EXPECT_DOUBLE_EQ(t.l2_l1.command_cycles, 0);
  EXPECT_DOUBLE_EQ(t.cost.pool_pixel_cycles, 0);
  EXPECT_DOUBLE_EQ(t.cost.pool_leftover_channel_cycles, 0);
  EXPECT_DOUBLE_EQ(t.cost.add_copy_cycles_per_element, 0.5 * t.cost.add_cycles_per_element);
  const std::string text =
      with_line(default_text(), "row_cycles", "row_cycles = 4\ncommand_cycles = 250");
  EXPECT_DOUBLE_EQ(parse_target(text, "t.toml").l2_l1.command_cycles, 250);
  const std::string negative =
      with_line(default_text(), "row_cycles", "row_cycles = 4\ncommand_cycles = -1");
  EXPECT_THROW(parse_target(negative, "t.toml"), Error);
}

TEST(Target, RejectsBadValues) {
  const auto code_of = [](const std::string& text) {
    try {
      parse_target(text, "t.toml");
    } catch (const Error& e) {
      return e.code();
    }
    return ErrorCode::internal;
  };
  EXPECT_EQ(code_of(with_line(default_text(), "cores", "cores = 0")), ErrorCode::invalid_config);
  EXPECT_EQ(code_of(with_line(default_text(), "cores", "cores = \"eight\"")),
            ErrorCode::invalid_config);
  EXPECT_EQ(code_of(with_line(default_text(), "tile_budget_bytes", "tile_budget_bytes = 60000")),
            ErrorCode::invalid_config);
  EXPECT_EQ(code_of(with_line(default_text(), "alignment_bytes", "alignment_bytes = 6")),
            ErrorCode::invalid_config);
  EXPECT_EQ(code_of("[target\nname = 1"), ErrorCode::invalid_config);
  // Byte counts are range-checked before the conversion (a fuzz finding).
  EXPECT_EQ(code_of(with_line(default_text(), "reserved_bytes", "reserved_bytes = 838860388608")),
            ErrorCode::invalid_config);
  EXPECT_EQ(code_of(with_line(default_text(), "reserved_bytes", "reserved_bytes = 1.5")),
            ErrorCode::invalid_config);
  EXPECT_EQ(code_of(with_line(default_text(), "reserved_bytes", "reserved_bytes = 0")),
            ErrorCode::internal)
      << "zero stays allowed";
  try {
    load_target("/nonexistent/gap8.toml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::io);
  }
}

TEST(Target, L1BudgetOverride) {
  Target t = load_default_target();
  set_l1_budget(t, 16000);
  EXPECT_EQ(t.l1_budget_bytes, 16000u);
  EXPECT_THROW(set_l1_budget(t, 0), Error);
  EXPECT_THROW(set_l1_budget(t, 64000), Error);  // no room for the stacks
}

// The library names the target and the budget, never a command-line flag.
TEST(Target, L1BudgetErrorNamesTheTargetNotAFlag) {
  Target t = load_default_target();
  const auto over = [&] { set_l1_budget(t, 64000); };
  test::expect_error(over, ErrorCode::usage,
                     {"target 'gap8': L1 tile budget 64000 bytes: must be in [1, ", "of stacks"});
  try {
    over();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace wren::backend
