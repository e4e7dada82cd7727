// Small valid inputs for every fuzz target, produced by wren's own code: the
// seed corpora (make_seeds.cpp) and the starting points of tests/hostile.
//  - onnx_import: synthetic NEMO and Quantlab models (tests/frontend/synthetic_net.h)
//  - plan_bind:   plans the back end compiles from random IR graphs (tests/exec/random_net.h)
//  - tof_csv, dory_golden: text in the readers' formats (golden via format_dory_golden)
//  - image:       gray PNG/PGM/JPEG and a colour PNG encoded by OpenCV
//  - manifest, target_toml, fusion_table: the repository's models/*.toml
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace wren::fuzz {

struct SeedFile {
  std::string name;  // file name inside the target's corpus folder
  std::vector<uint8_t> bytes;
};

// `source_dir` is the repository root (for models/); Error(io) when a file is missing.
std::vector<SeedFile> seed_files(std::string_view target, const std::filesystem::path& source_dir);

}  // namespace wren::fuzz
