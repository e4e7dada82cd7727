// Stable text forms of a compilation after each pass, for --print-after and
// text tests: no timing, no paths, numbers in decimal, one line per item.
//   graph passes (import .. check-graph)  the IR (ir::to_text)
//   place-memory                           the L2 buffers and each node's segment
//   tile                                   every layer's tiling
//   build-plan and later                   the plan: output heads, tensors, weights,
//                                          layers with their segments and cycles,
//                                          totals, memory map, post nodes
// A layer reads (dronet's first conv after "tile"; "build-plan" adds its
// segment, requant, L3 prefetch and node cycles):
//   layer 0 "Conv_0" conv2d kernel conv2d_im2col_ho tile 8x100x16/1 l1 34960 B double-buffered
//       26 tiles 8000000 MACs                                            (one line)
//     tile 0 slot 0 out r0+8 c0+100 o0+16 in r0+17 c0+200 i0+1 first last cycles 27540/796/2173
//       buffer input slot 0 offset 0 bytes 3400
//       dma-in l2 160000 -> l1 0: 1 x 1 x 3400 B, strides src 0/0 dst 0/0
// (transfers: count_2 x count_1 x inner bytes, strides _1/_2).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "wren/backend/compile.h"
#include "wren/ir/ir.h"
#include "wren/schema/plan_generated.h"

namespace wren::compiler {

std::string placement_text(const ir::Graph& graph, const backend::MemoryPlacement& memory);
std::string tiling_text(const ir::Graph& graph, const std::vector<backend::LayerTiling>& tilings);
std::string node_text(int index, const fb::NodeT& node);
std::string plan_text(const fb::PlanT& plan);

// The text after back-end pass `pass` of `c`, headed "// <what> after pass '<pass>'".
std::string backend_pass_text(std::string_view pass, const backend::Compilation& c);
// The same for a front-end pass (or check-graph): the IR.
std::string graph_pass_text(std::string_view pass, const ir::Graph& graph);

}  // namespace wren::compiler
