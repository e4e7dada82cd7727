// Replays every input kept in fuzz/regressions/<target>/ (crashes, hangs and
// contract violations the fuzzers found, and hand-made hostile inputs for the
// size limits) through the fuzz target function: each must now succeed or be
// a one-line wren::Error. Runs in every build, sanitized or not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "hostile_support.h"
#include "wren/fuzz/targets.h"

namespace wren::hostile {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryKeptInputIsSuccessOrOneLineError) {
  const fs::path root = source_dir() / "fuzz" / "regressions";
  ASSERT_TRUE(fs::is_directory(root)) << root << " is missing";
  int replayed = 0;
  for (const fuzz::Target& target : fuzz::all_targets()) {
    const fs::path dir = root / std::string(target.name);
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
      SCOPED_TRACE(entry.path().string());
      EXPECT_NO_THROW(target.fn(bytes));  // wren::Error is caught and checked inside
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0) << "no regression inputs under " << root;
}

TEST(FuzzRegressions, EveryFolderNamesATarget) {
  const fs::path root = source_dir() / "fuzz" / "regressions";
  for (const auto& entry : fs::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    bool known = false;
    for (const fuzz::Target& target : fuzz::all_targets())
      known = known || entry.path().filename() == target.name;
    EXPECT_TRUE(known) << entry.path() << " is not a fuzz target's name";
  }
}

}  // namespace
}  // namespace wren::hostile
