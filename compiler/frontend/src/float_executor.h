// Float execution of a FloatGraph with Eigen (im2col + GEMM for the
// convolutions): the calibration statistics and the per-layer reference
// activations of the quantizer. Checked against OpenCV DNN (tests/quantize).
#pragma once

#include <span>
#include <vector>

#include "float_graph.h"
#include "wren/frontend/heads.h"

namespace wren::frontend {

class FloatExecutor {
 public:
  explicit FloatExecutor(const FloatGraph& graph);

  // `input` is the network input in HWC order (already normalised). Returns
  // the output of ops[i] at index i, each in HWC order.
  std::vector<std::vector<float>> run(std::span<const float> input) const;

  const FloatGraph& graph() const { return graph_; }

 private:
  FloatGraph graph_;
  std::vector<std::vector<float>> weights_;  // per op, float copies (conv OHWI, linear [out][in])
};

// The heads from FloatExecutor::run()'s result: raw steering, collision
// through the sigmoid when the model has one.
HeadValues float_heads(const FloatGraph& graph, const std::vector<std::vector<float>>& layers);

}  // namespace wren::frontend
