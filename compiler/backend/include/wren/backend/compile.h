// The back end: integer graph + target -> plan, as named passes over one
// Compilation, in order:
//   check-graph        the graph is what the later passes rely on (check_graph.h)
//   place-memory       segment layouts, L2 activations / weights, L3 streaming
//                      (memory_placement.h)
//   tile               every layer tiled for L1 (tile_pass.h, tiler.h)
//   build-plan         the flatbuffers plan's object form (plan_builder.h)
//   attach-post-nodes  the perception post nodes, when requested (post_nodes.h)
//   serialize          the plan packed into bytes, once
// compile_graph() runs them all; wren::compiler::compile() runs the same
// passes after the front end's, with hooks (--print-after).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wren/backend/memory_placement.h"
#include "wren/backend/target.h"
#include "wren/backend/tile_pass.h"
#include "wren/backend/tiler.h"
#include "wren/ir/ir.h"
#include "wren/ir/output_heads.h"
#include "wren/perception/perceive.h"
#include "wren/schema/plan_generated.h"

namespace wren::backend {

// Perception post nodes to append to the plan (append_post_nodes).
struct PostNodeRequest {
  perception::PerceptionParams params;
  std::string fusion_table_source;  // "" = built-in default table
};

// What the passes read and what each one fills in.
struct Compilation {
  const ir::Graph* graph = nullptr;
  // The model's (frontend::ImportedModel::heads); a graph built by hand gets
  // PULP-Dronet's defaults.
  ir::OutputHeads heads;
  const Target* target = nullptr;
  TilerPolicy tiler = TilerPolicy::wren;
  // When set, tiles instead of `tiler`'s policy (a policy under test or
  // study); it must outlive the passes.
  const TilingPolicy* tiling_policy = nullptr;
  std::optional<PostNodeRequest> post_nodes;

  MemoryPlacement memory;            // place-memory
  std::vector<LayerTiling> tilings;  // tile
  std::unique_ptr<fb::PlanT> plan;   // build-plan, attach-post-nodes
  std::vector<uint8_t> plan_bytes;   // serialize
};

struct BackendPass {
  std::string_view name;
  std::string_view summary;
  void (*run)(Compilation&);
};

// The passes above, in order.
const std::vector<BackendPass>& backend_passes();

using BackendHook = std::function<void(std::string_view pass_name, const Compilation&)>;

// Runs backend_passes() on `c`, calling `after_pass` (if set) after each.
void run_backend_passes(Compilation& c, const BackendHook& after_pass = {});

struct CompileResult {
  std::vector<uint8_t> plan_bytes;  // a finished, verifiable plan
  std::string memory_map_text;      // format_memory_map() of L2
};

// The L2 memory map of a compilation past place-memory, as CompileResult says.
std::string memory_map_text(const Compilation& c);

// All the passes, no post nodes, wren's tiling policy. Throws
// Error(invalid_model) for an inconsistent graph and Error(does_not_fit) for
// a layer without a tiling or a network exceeding L2 (+ L3), naming what and
// by how much.
CompileResult compile_graph(const ir::Graph& graph, const Target& target,
                            const ir::OutputHeads& heads = {});

// Writes atomically (temporary name, then rename).
void write_plan_file(const std::filesystem::path& path, const std::vector<uint8_t>& bytes);

}  // namespace wren::backend
