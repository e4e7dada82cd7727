#include "wren/ir/prune.h"

#include <algorithm>

namespace wren::ir {

void prune(Graph& g) {
  // Ops in reverse: an op is live when its output is a graph output or feeds a live op.
  std::vector<bool> needed(g.tensors.size(), false);
  for (int id : g.outputs) needed[static_cast<std::size_t>(id)] = true;
  std::vector<bool> live(g.ops.size(), false);
  for (std::size_t i = g.ops.size(); i-- > 0;) {
    const Op& op = g.ops[i];
    if (!needed[static_cast<std::size_t>(op.output)]) continue;
    live[i] = true;
    for (int in : op.inputs) needed[static_cast<std::size_t>(in)] = true;
  }
  std::vector<Op> ops;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    if (live[i]) ops.push_back(std::move(g.ops[i]));
  }
  g.ops = std::move(ops);

  // Renumber tensors: input first, then in order of definition by the ops.
  std::vector<int> new_id(g.tensors.size(), -1);
  std::vector<Tensor> tensors;
  auto keep = [&](int id) {
    auto& slot = new_id[static_cast<std::size_t>(id)];
    if (slot < 0) {
      slot = static_cast<int>(tensors.size());
      tensors.push_back(g.tensors[static_cast<std::size_t>(id)]);
    }
    return slot;
  };
  g.input = keep(g.input);
  for (Op& op : g.ops) {
    for (int& in : op.inputs) in = keep(in);
    op.output = keep(op.output);
  }
  for (int& id : g.outputs) id = keep(id);
  g.tensors = std::move(tensors);
}

}  // namespace wren::ir
