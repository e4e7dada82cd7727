#include "wren/backend/tile_pass.h"

#include <array>

#include "wren/backend/dory_policy.h"
#include "wren/base/error.h"

namespace wren::backend {
namespace {

constexpr std::array<std::string_view, 3> kNames{"wren", "dory", "dory-blocking"};

bool is_dory(TilerPolicy policy) {
  return policy != TilerPolicy::wren;
}

}  // namespace

std::string_view tiler_policy_name(TilerPolicy policy) {
  const auto i = static_cast<std::size_t>(policy);
  return i < kNames.size() ? kNames[i] : "unknown";
}

std::optional<TilerPolicy> tiler_policy_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<TilerPolicy>(i);
  return std::nullopt;
}

std::vector<std::string_view> tiler_policy_names() {
  return {kNames.begin(), kNames.end()};
}

std::unique_ptr<TilingPolicy> make_tiling_policy(TilerPolicy policy) {
  switch (policy) {
    case TilerPolicy::wren: return std::make_unique<CheapestTimePolicy>();
    case TilerPolicy::dory: return std::make_unique<DoryPolicy>();
    case TilerPolicy::dory_blocking:
      return std::make_unique<DoryPolicy>(DoryOptions{.dma = DoryDma::always_blocking});
  }
  fail(ErrorCode::internal, "tiler policy {} has no TilingPolicy", static_cast<int>(policy));
}

WeightHome weight_home(TilerPolicy policy) {
  return is_dory(policy) ? WeightHome::l3 : WeightHome::l2_first;
}

void apply_policy_settings(TilerPolicy policy, Target& target) {
  if (is_dory(policy)) apply_dory_settings(target);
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
  for (int i = 0; i < n; ++i) {
    tilings.push_back(
        memory.rows_per_band(i) > 0
            ? tile_layer_in_bands(graph, i, target, memory, policy)
            : tile_layer(graph, i, target, layer_placement(graph, i, memory), policy));
  }
  return tilings;
}

}  // namespace wren::backend
