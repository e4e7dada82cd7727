// What the front end returns about a model: its integer graph and how the
// graph's int32 outputs are read (the heads are the model's, not the IR's).
#pragma once

#include "wren/ir/ir.h"
#include "wren/ir/output_heads.h"

namespace wren::frontend {

struct ImportedModel {
  ir::Graph graph;
  ir::OutputHeads heads;
};

}  // namespace wren::frontend
