// The "tile" pass: every layer of a placed graph tiled for L1 by a tiling
// policy. Policies are named (TilerPolicy, what a compile request selects)
// and make_tiling_policy() is the one place a name becomes a TilingPolicy
// (tiler.h), so a second policy (DORY-style: largest L1 occupancy under
// heuristics) is one enum value and one class. Only wren's own exists: the
// cheapest tiling under the cycle model (CheapestTimePolicy).
#pragma once

#include <memory>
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

// The policy object `policy` names.
std::unique_ptr<TilingPolicy> make_tiling_policy(TilerPolicy policy);

// The L2 addresses op `op_index` reads and writes under `memory`.
LayerPlacement layer_placement(const ir::Graph& graph, int op_index, const MemoryPlacement& memory);

// One tiling per op, in graph order, each by tile_layer() with `policy`;
// throws Error(does_not_fit) for the first layer without a tiling.
std::vector<LayerTiling> tile_graph(const ir::Graph& graph, const Target& target,
                                    const MemoryPlacement& memory, const TilingPolicy& policy);

}  // namespace wren::backend
