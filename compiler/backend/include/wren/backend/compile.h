// The back end's entry point: integer graph + target -> plan bytes.
//
// Steps: check the graph, lay out each node's constant data (param_layout),
// plan L2 (activations from their lifetimes, weights resident when they fit,
// else in L3 and streamed into double-buffered L2 staging buffers, largest
// segments moved first), tile every node (tile_layer), and serialise the
// flatbuffers plan (schema/plan.fbs) with its memory map, weights blob,
// target and cycle estimate.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "wren/backend/target.h"
#include "wren/ir/ir.h"

namespace wren::backend {

struct CompileResult {
  std::vector<uint8_t> plan_bytes;  // a finished, verifiable plan
  std::string memory_map_text;      // format_memory_map() of L2
};

// Throws Error(invalid_model) for an inconsistent graph and
// Error(does_not_fit) for a layer without a tiling or a network exceeding
// L2 (+ L3), naming what and by how much.
CompileResult compile_graph(const ir::Graph& graph, const Target& target);

// Writes atomically (temporary name, then rename).
void write_plan_file(const std::filesystem::path& path, const std::vector<uint8_t>& bytes);

}  // namespace wren::backend
