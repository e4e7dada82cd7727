// The fuzz targets: one function per reader that wren exposes to files users
// download and exchange. Each takes arbitrary bytes and must either succeed or
// throw wren::Error with a non-empty one-line message. The function catches
// wren::Error only and checks its message; anything else (another exception
// type, a crash, a sanitizer report, a hang) escapes, which is a finding.
//
// Used by the libFuzzer entry points (fuzz/src/libfuzzer_entry.cpp, one
// executable per target) and by tests/hostile, which replays every file of
// fuzz/regressions/<target>/ through the same function in every build.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace wren::fuzz {

using TargetFn = void (*)(std::span<const uint8_t> bytes);

void onnx_import(std::span<const uint8_t> bytes);   // import_onnx + check_onnx
void plan_bind(std::span<const uint8_t> bytes);     // verify_plan + bind_plan
void tof_csv(std::span<const uint8_t> bytes);       // parse_tof_csv
void dory_golden(std::span<const uint8_t> bytes);   // read_dory_golden + golden_integers
void manifest(std::span<const uint8_t> bytes);      // parse_manifest
void target_toml(std::span<const uint8_t> bytes);   // backend::parse_target
void fusion_table(std::span<const uint8_t> bytes);  // parse_fusion_table
void image(std::span<const uint8_t> bytes);         // load_gray_image

struct Target {
  std::string_view name;  // folder name under the seed corpus and fuzz/regressions
  TargetFn fn;
};

// Every target, in a fixed order.
std::span<const Target> all_targets();

}  // namespace wren::fuzz
