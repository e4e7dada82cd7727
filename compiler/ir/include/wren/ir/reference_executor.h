// Untiled, single-threaded execution of a graph on the reference kernels
// (conv2d_ref, maxpool_ref, avgpool_ref, add_ref, linear_ref): the oracle
// that the tiled runtime and the golden files are compared with.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "wren/ir/ir.h"

namespace wren::ir {

// A dense HWC tensor's contents.
struct TensorData {
  Shape shape;
  DType dtype = DType::u8;
  std::vector<std::byte> bytes;

  long long elements() const { return shape.elements(); }
  // Element i (HWC order) widened to int32.
  int32_t at(std::size_t i) const;
  static TensorData zeros(Shape shape, DType dtype);
  // Throws Error(invalid_data) when a value does not fit `dtype`.
  static TensorData from_values(Shape shape, DType dtype, const std::vector<int32_t>& values);
};

// Runs every op in order. Returns the output of ops[i] at index i.
// Throws Error(invalid_model) when the graph fails infer_shapes (checked
// first, on a copy), Error(invalid_data) when `input` does not match the
// graph input's shape and dtype.
std::vector<TensorData> run_reference(const Graph& graph, const TensorData& input);

}  // namespace wren::ir
