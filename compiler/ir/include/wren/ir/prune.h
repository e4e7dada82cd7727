// Dead code removal: ops whose outputs reach no graph output are removed,
// then tensors no op, input or output refers to, with ids renumbered in
// order of first definition so that the text form stays stable.
#pragma once

#include "wren/ir/ir.h"

namespace wren::ir {

// Pass "prune".
void prune(Graph& graph);

}  // namespace wren::ir
