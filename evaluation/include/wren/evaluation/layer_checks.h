// What `wren verify` compares: every layer of a graph run on the reference
// executor against its golden file, and a fused add's stage value against
// its own file where the folder has one (golden_stages.h). One definition
// for the CLI and the Python package.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "wren/evaluation/golden.h"
#include "wren/formats/dory_golden.h"
#include "wren/ir/ir.h"
#include "wren/ir/reference_executor.h"

namespace wren::evaluation {

struct LayerCheck {
  std::size_t layer = 0;  // the graph's op index
  bool stage = false;     // an add's sum before its output stage, not the layer's output
  std::string name;       // the op's name; "NAME (sum)" for a stage
  std::string op;         // the op's type name; "add stage" for a stage
  ir::TensorData actual;  // logical values (copies summed)
  formats::GoldenTensor expected;
  LayerComparison comparison;
};

// Compares `stored` (ir::run_reference's outputs of `input` on `graph`) with
// the golden files of `dir` for the network input file `input_file`
// (read_staged_goldens): one check per layer, preceded by its stage's check
// when the folder has that file. Errors as read_staged_goldens and
// compare_with_golden.
std::vector<LayerCheck> check_layers(const ir::Graph& graph, const ir::TensorData& input,
                                     const std::vector<ir::TensorData>& stored,
                                     const std::filesystem::path& dir,
                                     const std::filesystem::path& input_file);

}  // namespace wren::evaluation
