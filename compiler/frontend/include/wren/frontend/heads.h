// The two PULP-Dronet heads in real units, and the quantized graph run on an
// image to read them: what the quantizer scores its candidate ranges on, and
// what evaluation (wren/evaluation) compares with the float model.
#pragma once

#include <vector>

#include "wren/formats/image.h"
#include "wren/ir/ir.h"
#include "wren/ir/output_heads.h"
#include "wren/ir/reference_executor.h"

namespace wren::frontend {

// Raw steering, collision probability.
struct HeadValues {
  double steering = 0.0;
  double collision = 0.0;
};

// Runs `graph` on an image of the input's size (uint8 pixels); the output of
// ops[i] at index i.
std::vector<ir::TensorData> run_quantized(const ir::Graph& graph, const formats::GrayImage& image);

// The heads in real units from run_quantized()'s result: raw int32 times the
// output tensor's scale; sigmoid on the collision head when `heads` says so.
HeadValues quantized_heads(const ir::Graph& graph, const ir::OutputHeads& heads,
                           const std::vector<ir::TensorData>& outputs);

}  // namespace wren::frontend
