// Helpers of the hostile-input tests: run a reader, capture its wren::Error,
// and check the contract (the expected code, one non-empty line).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "expect_error.h"
#include "wren/base/error.h"

namespace wren::hostile {

struct Failure {
  ErrorCode code;
  std::string message;
};

// nullopt when `body` returns; other exception types escape (a test failure).
template <class Body>
std::optional<Failure> failure_of(Body&& body) {
  try {
    body();
  } catch (const Error& e) {
    return Failure{e.code(), e.what()};
  }
  return std::nullopt;
}

inline bool one_line(const std::string& s) {
  return !s.empty() && s.find('\n') == std::string::npos;
}

// Flips `count` single bits of `bytes` at positions spread over the file, one
// at a time; `body(damaged)` must succeed or fail with one of `codes` on one
// line. Returns how many were rejected.
template <class Body>
int flips_rejected(const std::vector<uint8_t>& bytes, int count,
                   std::initializer_list<ErrorCode> codes, Body&& body) {
  int rejected = 0;
  for (int i = 0; i < count; ++i) {
    std::vector<uint8_t> damaged = bytes;
    const std::size_t bit = (static_cast<std::size_t>(i) * 2654435761u) % (bytes.size() * 8);
    damaged[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    const std::optional<Failure> f = failure_of([&] { body(damaged); });
    if (!f) continue;
    ++rejected;
    bool known = false;
    for (ErrorCode c : codes) known = known || c == f->code;
    EXPECT_TRUE(known) << "bit " << bit << ": " << error_code_name(f->code) << ": " << f->message;
    EXPECT_TRUE(one_line(f->message)) << f->message;
  }
  return rejected;
}

// Prefixes of `bytes` at `count` lengths spread over [0, size).
inline std::vector<std::vector<uint8_t>> truncations(const std::vector<uint8_t>& bytes, int count) {
  std::vector<std::vector<uint8_t>> out;
  const std::size_t step = std::max<std::size_t>(1, bytes.size() / static_cast<std::size_t>(count));
  for (std::size_t n = 0; n < bytes.size(); n += step)
    out.emplace_back(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
  return out;
}

// A file of the test holding `bytes` (in the gtest temp folder, named after the test).
inline std::filesystem::path write_temp(const std::string& name,
                                        const std::vector<uint8_t>& bytes) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path p =
      std::filesystem::path(::testing::TempDir()) /
      (std::string("wren-hostile-") + info->test_suite_name() + "-" + info->name() + "-" + name);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  return p;
}

inline std::vector<uint8_t> bytes_of(std::string_view s) {
  return {s.begin(), s.end()};
}

inline std::filesystem::path source_dir() {
  const char* dir = std::getenv("WREN_SOURCE_DIR");
  return dir != nullptr ? std::filesystem::path(dir)
                        : std::filesystem::path(WREN_HOSTILE_SOURCE_DIR);
}

}  // namespace wren::hostile
