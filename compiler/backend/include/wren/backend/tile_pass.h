// The "tile" pass: every layer of a placed graph tiled for L1 by a tiling
// policy. Policies are named (TilerPolicy, what a compile request selects)
// and make_tiling_policy() is the one place a name becomes a TilingPolicy
// (tiler.h): wren's own, the cheapest tiling under the cycle model
// (CheapestTimePolicy), and DORY's, the largest L1 occupancy under its
// heuristics with its DMA schedule (DoryPolicy, dory_policy.h).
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

// dory: DORY's schedule as measured (6d01e9c); dory_blocking: every
// transfer blocking, as later DORY runs on the GAP8 board.
enum class TilerPolicy : uint8_t { wren, dory, dory_blocking };

// "wren", "dory", "dory-blocking"
std::string_view tiler_policy_name(TilerPolicy policy);
std::optional<TilerPolicy> tiler_policy_from_name(std::string_view name);
// Every name, in enum order.
std::vector<std::string_view> tiler_policy_names();

// The policy object `policy` names.
std::unique_ptr<TilingPolicy> make_tiling_policy(TilerPolicy policy);
// Where the policy's plans keep weights.
WeightHome weight_home(TilerPolicy policy);
// The target a policy compiles for: DORY's memory settings for DORY's
// policies (apply_dory_settings), the target itself for wren's.
void apply_policy_settings(TilerPolicy policy, Target& target);

// The L2 addresses op `op_index` reads and writes under `memory`.
LayerPlacement layer_placement(const ir::Graph& graph, int op_index, const MemoryPlacement& memory);

// Op `op_index`, whose input or output lives in L3, tiled band by band
// (l3_bands.h): each band as a layer of its own on its L2 rows or staging
// buffers, every band with the first band's kernel.
LayerTiling tile_layer_in_bands(const ir::Graph& graph, int op_index, const Target& target,
                                const MemoryPlacement& memory, const TilingPolicy& policy);

// One tiling per op, in graph order, each by tile_layer() with `policy`;
// throws Error(does_not_fit) for the first layer without a tiling.
std::vector<LayerTiling> tile_graph(const ir::Graph& graph, const Target& target,
                                    const MemoryPlacement& memory, const TilingPolicy& policy);

}  // namespace wren::backend
