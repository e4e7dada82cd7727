// Damaged plans in the tests: a plan edited through its unpacked object
// API, run or bound, and the one-line Error(invalid_plan) it must give.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "exec_support.h"
#include "wren/base/error.h"

namespace wren::exec_test {

// Loads and binds `bytes`; returns the error code (or nullopt when the
// plan binds and runs).
inline std::optional<ErrorCode> try_run(const std::vector<uint8_t>& bytes, runtime::ExecMode mode,
                                        std::string* message = nullptr, bool checked = true) {
  try {
    runtime::Executor ex(
        load_plan_bytes(bytes, "damaged.wplan"),
        runtime::ExecOptions{.mode = mode,
                             .cores = 2,
                             .host_threads = 2,
                             .checked = checked && mode == runtime::ExecMode::emulate});
    const auto& in = ex.input_tensor();
    std::vector<std::byte> input(in.bytes, std::byte{7});
    ex.run(input);
    return std::nullopt;
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
}

// Applies `edit` to the unpacked plan and re-serialises it.
template <class Edit>
std::vector<uint8_t> edited(const std::vector<uint8_t>& bytes, Edit edit) {
  auto plan = load_plan_bytes(bytes, "p").unpack();
  edit(*plan);
  return pack_plan(*plan);
}

inline void expect_invalid_plan(const std::vector<uint8_t>& bytes, const std::string& needle) {
  for (runtime::ExecMode mode : {runtime::ExecMode::emulate, runtime::ExecMode::fast}) {
    std::string message;
    const auto code = try_run(bytes, mode, &message);
    ASSERT_TRUE(code.has_value()) << needle << ": the damaged plan ran";
    EXPECT_EQ(*code, ErrorCode::invalid_plan) << message;
    EXPECT_NE(message.find(needle), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
  }
}

}  // namespace wren::exec_test
