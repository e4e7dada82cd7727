// How a model's int32 outputs are read: which output channel is PULP-Dronet's
// steering head and which its collision head, and whether the collision
// logit still needs its sigmoid. Not part of ir::Graph, which describes only
// the integer ops: the front end reports the heads beside the graph (from the
// ONNX Gather / Sigmoid after the last layer) and the back end writes them
// into the plan. The defaults are PULP-Dronet's, which graphs built by hand
// get.
#pragma once

namespace wren::ir {

struct OutputHeads {
  int steering_index = 0;
  int collision_index = 1;
  bool collision_sigmoid = true;
};

}  // namespace wren::ir
