// The "tile" pass: every layer of a placed graph tiled for L1 by a tiling
// policy. Only wren's own policy exists (tile_layer: the cheapest tiling under
// the cycle model); the policy is named so that a second one (DORY-style:
// largest L1 occupancy under heuristics) can sit beside it.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "wren/backend/memory_placement.h"
#include "wren/backend/target.h"
#include "wren/backend/tiler.h"
#include "wren/ir/ir.h"

namespace wren::backend {

enum class TilerPolicy : uint8_t { wren };

std::string_view tiler_policy_name(TilerPolicy policy);  // "wren"
std::optional<TilerPolicy> tiler_policy_from_name(std::string_view name);

// The L2 addresses op `op_index` reads and writes under `memory`.
LayerPlacement layer_placement(const ir::Graph& graph, int op_index, const MemoryPlacement& memory);

// One tiling per op, in graph order; throws Error(does_not_fit) for the
// first layer without a tiling (see tile_layer).
std::vector<LayerTiling> tile_graph(const ir::Graph& graph, const Target& target,
                                    const MemoryPlacement& memory, TilerPolicy policy);

}  // namespace wren::backend
