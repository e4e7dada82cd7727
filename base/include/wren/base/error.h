// Errors in wren: every library reports failure by throwing wren::Error; only
// the command line catches it, prints its one-line message and exits with its
// code. The codes are part of the CLI contract (README, "Exit codes").
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace wren {

enum class ErrorCode : int {
  internal = 1,        // a bug in wren: an invariant did not hold
  usage = 2,           // bad command-line arguments
  io = 3,              // a file could not be opened, read or written
  invalid_model = 4,   // ONNX that wren cannot read or lower
  invalid_data = 5,    // inputs, golden files, images, ToF logs
  does_not_fit = 6,    // no tiling in L1, or the network exceeds L2+L3
  invalid_plan = 7,    // corrupt, truncated or version-mismatched plan
  mismatch = 8,        // verification found differing elements
  invalid_config = 9,  // target description, manifest, fusion table
};

const char* error_code_name(ErrorCode code);

// `text` with every control character but tab escaped (\n, \r, \xNN), so
// that a message quoting file contents stays one line.
std::string escape_control_chars(std::string_view text);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message)
      : std::runtime_error(escape_control_chars(message)), code_(code) {}
  ErrorCode code() const { return code_; }
  int exit_code() const { return static_cast<int>(code_); }

 private:
  ErrorCode code_;
};

// Throws Error(code, formatted message).
template <typename... Args>
[[noreturn]] void fail(ErrorCode code, fmt::format_string<Args...> format, Args&&... args) {
  throw Error(code, fmt::format(format, std::forward<Args>(args)...));
}

// For invariants whose violation is a bug in wren, not bad input.
#define WREN_ASSERT(cond)                                                                      \
  do {                                                                                         \
    if (!(cond))                                                                               \
      ::wren::fail(::wren::ErrorCode::internal, "internal error: {} ({}:{})", #cond, __FILE__, \
                   __LINE__);                                                                  \
  } while (0)

}  // namespace wren
