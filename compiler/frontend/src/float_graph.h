// The float model as the post-training quantizer sees it: a private float IR
// in HWC order whose ops correspond one to one to the integer ops the
// quantizer emits (same names), read from a float ONNX model.
//
// Patterns read (docs/integer-semantics.md, "Float models"):
//   Conv [-> BatchNormalization] [-> Clip | Relu]   one conv op, BN folded in double
//   MaxPool                                          one maxpool op
//   Add [-> Clip | Relu]                             one add op (two activations)
//   Flatten -> Gemm | MatMul                         one linear op, weights permuted CHW -> HWC
//   Gather(k) [-> Sigmoid] after the linear op       the steering / collision heads
// Identity and Dropout pass their input through; Constant nodes are values.
// Anything else is Error(invalid_model) naming the file and the node.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "onnx_model.h"
#include "wren/ir/ir.h"
#include "wren/ir/output_heads.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/pool.h"

namespace wren::frontend {

enum class FloatOpType { conv, batchnorm, maxpool, add, linear };

struct FloatTensor {
  std::string name;  // ONNX value
  ir::Shape shape;
  bool non_negative = false;  // every value >= 0 by construction (Clip/Relu, or max/add of such)
};

struct FloatOp {
  std::string name;  // ONNX name of the anchor node (Conv, MaxPool, Add, Gemm)
  FloatOpType type = FloatOpType::conv;
  std::vector<int> inputs;  // tensor ids
  int output = -1;
  kernels::Conv2dParams conv;              // conv geometry (dtypes unused)
  kernels::Pool2dParams pool;              // maxpool geometry (dtypes unused)
  int in_features = 0, out_features = 0;   // linear
  std::vector<double> weights;             // conv: OHWI; linear: [out][in], in in HWC order
  std::vector<double> bias;                // conv and linear: one per output channel
  std::vector<double> bn_scale, bn_shift;  // batchnorm (unfolded reading only): y = x*scale + shift
  double lo = -std::numeric_limits<double>::infinity();  // activation clamp (Clip / Relu)
  double hi = std::numeric_limits<double>::infinity();
  std::vector<std::string> source_nodes;  // ONNX nodes fused into this op
};

struct FloatGraph {
  std::string name;
  std::vector<FloatTensor> tensors;
  std::vector<FloatOp> ops;  // topological order (model order)
  int input = -1;            // tensor id of the network input
  int output = -1;           // tensor id of the linear op's output (raw heads)
  ir::OutputHeads heads;
  // ONNX graph outputs of the two heads (after Gather / Sigmoid); empty when
  // the linear op's output is itself the graph output.
  std::string steering_value, collision_value;

  const FloatTensor& tensor(int id) const { return tensors.at(static_cast<std::size_t>(id)); }
};

struct FloatReadOptions {
  // false keeps BatchNormalization as its own op (to check the folding).
  bool fold_batchnorm = true;
};

FloatGraph read_float_model(const OnnxModel& model, const FloatReadOptions& options = {});

// A float model: BatchNormalization or a Conv with non-integral weights, and
// none of the integer dialects' markers (Cast, Floor, Div, Quantlab's
// attributed Add).
bool is_float_model(const OnnxModel& model);

}  // namespace wren::frontend
