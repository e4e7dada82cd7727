// Error expectations and the repository location, shared by every test area.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "wren/base/error.h"

namespace wren::test {

// Runs `fn`, expects a wren::Error with `code` whose message is one line and
// contains every string of `parts`.
template <class Parts>
void expect_error_containing(const std::function<void()>& fn, ErrorCode code, const Parts& parts) {
  try {
    fn();
    ADD_FAILURE() << "no error thrown, expected " << error_code_name(code);
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.code(), code) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    for (std::string_view part : parts) {
      EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
    }
  }
}

inline void expect_error(const std::function<void()>& fn, ErrorCode code,
                         std::initializer_list<std::string_view> parts) {
  expect_error_containing(fn, code, parts);
}
inline void expect_error(const std::function<void()>& fn, ErrorCode code,
                         const std::vector<std::string>& parts) {
  expect_error_containing(fn, code, parts);
}
inline void expect_error(const std::function<void()>& fn, ErrorCode code, std::string_view part) {
  expect_error_containing(fn, code, std::initializer_list<std::string_view>{part});
}

// The repository root, from the WREN_SOURCE_DIR that ctest sets.
inline std::filesystem::path source_dir() {
  const char* dir = std::getenv("WREN_SOURCE_DIR");
  if (dir == nullptr || *dir == '\0') {
    ADD_FAILURE() << "WREN_SOURCE_DIR is not set (run the tests through ctest)";
    return {};
  }
  return dir;
}

}  // namespace wren::test
