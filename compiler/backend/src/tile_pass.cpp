#include "wren/backend/tile_pass.h"

#include "wren/base/error.h"

namespace wren::backend {

std::string_view tiler_policy_name(TilerPolicy policy) {
  switch (policy) {
    case TilerPolicy::wren: return "wren";
  }
  return "unknown";
}

std::optional<TilerPolicy> tiler_policy_from_name(std::string_view name) {
  if (name == "wren") return TilerPolicy::wren;
  return std::nullopt;
}

std::unique_ptr<TilingPolicy> make_tiling_policy(TilerPolicy policy) {
  switch (policy) {
    case TilerPolicy::wren: return std::make_unique<CheapestTimePolicy>();
  }
  fail(ErrorCode::internal, "tiler policy {} has no TilingPolicy", static_cast<int>(policy));
}

LayerPlacement layer_placement(const ir::Graph& graph, int op_index,
                               const MemoryPlacement& memory) {
  const std::size_t i = static_cast<std::size_t>(op_index);
  const ir::Op& op = graph.ops[i];
  LayerPlacement placement;
  for (int id : op.inputs) placement.input_l2_offsets.push_back(memory.tensor_offset(id));
  placement.output_l2_offset = memory.tensor_offset(op.output);
  if (memory.layouts[i].bytes > 0) {
    const int b = memory.segment_buffer[i];
    placement.params_l2_offset =
        static_cast<uint32_t>(memory.l2[static_cast<std::size_t>(b)].offset);
  }
  return placement;
}

std::vector<LayerTiling> tile_graph(const ir::Graph& graph, const Target& target,
                                    const MemoryPlacement& memory, const TilingPolicy& policy) {
  std::vector<LayerTiling> tilings;
  const int n = static_cast<int>(graph.ops.size());
  for (int i = 0; i < n; ++i)
    tilings.push_back(tile_layer(graph, i, target, layer_placement(graph, i, memory), policy));
  return tilings;
}

}  // namespace wren::backend
