// The back end's first pass ("check-graph"): everything the later passes rely
// on about an integer graph (arity, tensors produced before use, each op's
// params against its tensors' shapes and types, weight and requant sizes,
// pooled copies), so that they may index without checking.
#pragma once

#include "wren/ir/ir.h"

namespace wren::backend {

// Throws Error(invalid_model) naming the graph or the layer and what was expected.
void check_graph(const ir::Graph& graph);

}  // namespace wren::backend
