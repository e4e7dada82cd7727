// Shape inference and validation: recomputes every op's output shape from
// its parameters and input tensors, and checks that parameters, tensors,
// dtypes, weight / bias / requant sizes agree. Throws Error(invalid_model)
// naming the op and the first inconsistency.
#pragma once

#include "wren/ir/ir.h"

namespace wren::ir {

// Pass "infer-shapes". Output tensors whose shape is unset (all dims 0) get
// the inferred shape; a set shape must equal it.
void infer_shapes(Graph& graph);

// Output shape of `op` implied by its parameters (no checks).
Shape inferred_output_shape(const Op& op);

}  // namespace wren::ir
