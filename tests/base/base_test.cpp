#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "expect_error.h"
#include "wren/base/atomic_file.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  auto dir =
      fs::temp_directory_path() / ("wren_base_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Error, CarriesCodeAndFormattedMessage) {
  try {
    wren::fail(wren::ErrorCode::does_not_fit, "layer {} needs {} bytes", "conv1", 70000);
    FAIL() << "fail() returned";
  } catch (const wren::Error& e) {
    EXPECT_EQ(e.code(), wren::ErrorCode::does_not_fit);
    EXPECT_EQ(e.exit_code(), 6);
    EXPECT_STREQ(e.what(), "layer conv1 needs 70000 bytes");
  }
}

TEST(Error, ExitCodesAreDistinctAndNamed) {
  const wren::ErrorCode codes[] = {wren::ErrorCode::internal,
                                   wren::ErrorCode::usage,
                                   wren::ErrorCode::io,
                                   wren::ErrorCode::invalid_model,
                                   wren::ErrorCode::invalid_data,
                                   wren::ErrorCode::does_not_fit,
                                   wren::ErrorCode::invalid_plan,
                                   wren::ErrorCode::mismatch,
                                   wren::ErrorCode::invalid_config};
  for (std::size_t i = 0; i < std::size(codes); ++i) {
    EXPECT_NE(static_cast<int>(codes[i]), 0);
    EXPECT_STRNE(wren::error_code_name(codes[i]), "unknown");
    for (std::size_t j = i + 1; j < std::size(codes); ++j) EXPECT_NE(codes[i], codes[j]);
  }
}

TEST(DataPath, EnvironmentVariableComesFirst) {
  auto dir = fresh_dir("env");
  fs::create_directories(dir / "models" / "x");
  ::setenv("WREN_DATA_DIR", dir.c_str(), 1);
  EXPECT_EQ(wren::data_search_path().front(), dir);
  EXPECT_EQ(wren::find_data("models/x"), (dir / "models" / "x").lexically_normal());
  ::unsetenv("WREN_DATA_DIR");
  fs::remove_all(dir);
}

TEST(DataPath, MissingDataNamesWhatWasSearched) {
  wren::test::expect_error([] { wren::find_data("models/does-not-exist-anywhere"); },
                           wren::ErrorCode::io, {"does-not-exist-anywhere", "WREN_DATA_DIR"});
}

TEST(OwnData, InstalledLocationComesBeforeTheSourceTree) {
  const auto roots = wren::own_data_search_path();
  ASSERT_EQ(roots.size(), 2u);
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  EXPECT_EQ(roots[0], (exe.parent_path() / ".." / "share" / "wren").lexically_normal());
  EXPECT_EQ(roots[1], wren::test::source_dir());
}

TEST(OwnData, BuildTreeBinaryFindsTheSourceTreeCopy) {
  // This test binary is not installed: no share/wren next to it.
  EXPECT_EQ(wren::find_own_data("models/targets/gap8.toml"),
            (wren::test::source_dir() / "models" / "targets" / "gap8.toml").lexically_normal());
}

TEST(OwnData, MissingFileNamesEveryPlaceSearched) {
  wren::test::expect_error(
      [] { wren::find_own_data("models/targets/no-such-target.toml"); }, wren::ErrorCode::io,
      {"models/targets/no-such-target.toml", "share/wren", wren::test::source_dir().string()});
}

TEST(AtomicFile, CommitRenamesIntoPlace) {
  auto dir = fresh_dir("commit");
  const auto target = dir / "out.txt";
  {
    wren::AtomicFile f(target);
    f.stream() << "hello";
    EXPECT_FALSE(fs::exists(target));
    f.commit();
  }
  EXPECT_EQ(read_all(target), "hello");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, UncommittedWriteLeavesOldContentAndNoTemporary) {
  auto dir = fresh_dir("abort");
  const auto target = dir / "out.txt";
  wren::write_file_atomic(target, std::string_view("old"));
  {
    wren::AtomicFile f(target);
    f.stream() << "half-written";
  }  // destroyed without commit, as when an exception unwinds
  EXPECT_EQ(read_all(target), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, UnwritableDirectoryIsAnIoError) {
  wren::test::expect_error(
      [] { wren::write_file_atomic("/nonexistent-dir-for-wren/out.txt", std::string_view("x")); },
      wren::ErrorCode::io, "/nonexistent-dir-for-wren/out.txt");
}

}  // namespace

namespace wren {
namespace {

TEST(Error, MessagesStayOneLineWhateverTheyQuote) {
  const Error e(ErrorCode::invalid_config, "f.toml: 'a\nb\r\x01\x7f\tc' is not one of x, y");
  EXPECT_EQ(std::string(e.what()), "f.toml: 'a\\nb\\r\\x01\\x7f\tc' is not one of x, y");
  EXPECT_EQ(e.code(), ErrorCode::invalid_config);
  try {
    fail(ErrorCode::io, "{}: cannot read", "dir\nname");
  } catch (const Error& f) {
    EXPECT_EQ(std::string(f.what()), "dir\\nname: cannot read");
  }
  EXPECT_EQ(escape_control_chars("plain text, tab\tkept"), "plain text, tab\tkept");
}

}  // namespace
}  // namespace wren
