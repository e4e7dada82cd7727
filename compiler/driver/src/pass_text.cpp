#include "wren/compiler/pass_text.h"

#include <fmt/format.h>

#include "wren/backend/memory_planner.h"
#include "wren/backend/plan_builder.h"
#include "wren/backend/post_nodes.h"
#include "wren/ir/text.h"
#include "wren/kernels/kernel_id.h"
#include "wren/schema/plan_reader.h"

namespace wren::compiler {
namespace {

std::string transfer_text(std::string_view indent, std::string_view what,
                          const fb::DmaTransfer& t) {
  return fmt::format("{}{} {} {} -> {} {}: {} x {} x {} B, strides src {}/{} dst {}/{}\n", indent,
                     what, fb::EnumNameMemLevel(t.src_level()), t.src_offset(),
                     fb::EnumNameMemLevel(t.dst_level()), t.dst_offset(), t.count_2(), t.count_1(),
                     t.inner_bytes(), t.src_stride_1(), t.src_stride_2(), t.dst_stride_1(),
                     t.dst_stride_2());
}

std::string tile_text(int index, const fb::TileT& t) {
  std::string s =
      fmt::format("    tile {} slot {} out r{}+{} c{}+{} o{}+{} in r{}+{} c{}+{} i{}+{}{}{}", index,
                  t.slot, t.out_row_begin, t.out_rows, t.out_col_begin, t.out_cols, t.out_ch_begin,
                  t.out_chs, t.in_row_begin, t.in_rows, t.in_col_begin, t.in_cols, t.in_ch_begin,
                  t.in_chs, t.in_ch_first ? " first" : "", t.in_ch_last ? " last" : "");
  if (t.cycles) {
    s += fmt::format(" cycles {}/{}/{}", t.cycles->compute, t.cycles->dma_in, t.cycles->dma_out);
  }
  s += "\n";
  for (const auto& b : t.buffers) {
    s += fmt::format("      buffer {} slot {} offset {} bytes {}", fb::EnumNameBufferKind(b->kind),
                     b->slot, b->offset, b->bytes);
    if (b->bytes_per_core != 0) s += fmt::format(" per-core {}", b->bytes_per_core);
    s += "\n";
  }
  for (const fb::DmaTransfer& d : t.dma_in) s += transfer_text("      ", "dma-in", d);
  for (const fb::DmaTransfer& d : t.dma_out) s += transfer_text("      ", "dma-out", d);
  return s;
}

std::string segment_text(const fb::ParamSegmentT& s) {
  return fmt::format(
      "  segment {} B blob {} at {} {} exec l2 {}: weights {}+{} requant {}/{}+{} bias {}+{}\n",
      s.bytes, s.blob_offset, fb::EnumNameMemLevel(s.level), s.level_offset, s.exec_l2_offset,
      s.weights_offset, s.weights_bytes, s.mul_offset, s.add_offset, s.requant_bytes, s.bias_offset,
      s.bias_bytes);
}

std::string tensor_text(int index, const fb::TensorT& t) {
  std::string s =
      fmt::format("tensor %{} \"{}\" {} [{}, {}, {}] {} offset {} bytes {} uses {}..{}", index,
                  t.name, fb::EnumNameDType(t.dtype), t.h, t.w, t.c, fb::EnumNameMemLevel(t.level),
                  t.offset, t.bytes, t.first_use, t.last_use);
  if (t.copies != 1) s += fmt::format(" copies {}", t.copies);
  if (t.scale != 0.0) s += fmt::format(" scale {}", t.scale);
  if (!t.channel_scales.empty())
    s += fmt::format(" scales [{}]", fmt::join(t.channel_scales, ", "));
  return s + "\n";
}

}  // namespace

std::string placement_text(const ir::Graph& graph, const backend::MemoryPlacement& memory) {
  std::string s = fmt::format("l2 peak {} B, l3 {} B\n", memory.l2_peak, memory.l3_bytes);
  s += backend::format_memory_map(memory.l2, static_cast<int>(graph.ops.size()));
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    const backend::ParamLayout& l = memory.layouts[i];
    if (l.bytes == 0) continue;
    const uint64_t l2 = memory.l2[static_cast<std::size_t>(memory.segment_buffer[i])].offset;
    s += memory.in_l3[i] ? fmt::format("segment {} \"{}\" {} B in L3 at {}, staged in L2 at {}\n",
                                       i, graph.ops[i].name, l.bytes, memory.l3_offset[i], l2)
                         : fmt::format("segment {} \"{}\" {} B in L2 at {}\n", i, graph.ops[i].name,
                                       l.bytes, l2);
  }
  for (std::size_t t = 0; t < graph.tensors.size(); ++t) {
    if (!memory.tensor_lives_in_l3(static_cast<int>(t))) continue;
    s += fmt::format("tensor {} \"{}\" {} B in L3 at {}\n", t, graph.tensors[t].name,
                     backend::tensor_bytes(graph.tensors[t]), memory.tensor_l3_offset[t]);
  }
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    if (memory.rows_per_band(static_cast<int>(i)) > 0)
      s += fmt::format("layer {} \"{}\" in bands of {} output rows\n", i, graph.ops[i].name,
                       memory.rows_per_band(static_cast<int>(i)));
  }
  return s;
}

std::string node_text(int index, const fb::NodeT& n) {
  std::string s = fmt::format(
      "layer {} \"{}\" {} kernel {} tile {}x{}x{}/{} l1 {} B {} {} tiles {} MACs\n", index, n.name,
      fb::EnumNameOpType(n.op), kernels::kernel_name(static_cast<kernels::KernelId>(n.kernel)),
      n.tile_out_rows, n.tile_out_cols, n.tile_out_chs, n.tile_in_chs, n.l1_bytes,
      n.double_buffered ? "double-buffered" : "single-buffered", n.tiles.size(), n.macs);
  if (n.segment) s += segment_text(*n.segment);
  if (n.requant) {
    s += fmt::format("  requant {} channels shift {} range [{}, {}]\n", n.requant->channels,
                     n.requant->shift, n.requant->lo, n.requant->hi);
  }
  for (const fb::DmaTransfer& d : n.l3_prefetch) s += transfer_text("  ", "l3-prefetch", d);
  for (std::size_t b = 0; b < n.l3_bands.size(); ++b) {
    const fb::L3BandT& band = *n.l3_bands[b];
    s += fmt::format("  band {} tiles {}..{} l3 {} cycles\n", b, band.first_tile,
                     band.first_tile + band.tiles - 1, band.cycles);
    for (const fb::DmaTransfer& d : band.load) s += transfer_text("    ", "band-load", d);
    for (const fb::DmaTransfer& d : band.store) s += transfer_text("    ", "band-store", d);
  }
  if (n.cycles) {
    s += fmt::format("  cycles compute {} dma-in {} dma-out {} l3 {} total {} bound {}\n",
                     n.cycles->compute, n.cycles->dma_in, n.cycles->dma_out, n.cycles->l3,
                     n.cycles->total, fb::EnumNameBound(n.cycles->bound));
  }
  for (std::size_t t = 0; t < n.tiles.size(); ++t) s += tile_text(static_cast<int>(t), *n.tiles[t]);
  return s;
}

std::string tiling_text(const ir::Graph& graph, const std::vector<backend::LayerTiling>& tilings) {
  std::string s;
  for (std::size_t i = 0; i < tilings.size(); ++i)
    s += node_text(static_cast<int>(i), *backend::tiled_node(graph.ops[i], tilings[i]));
  return s;
}

std::string plan_text(const fb::PlanT& plan) {
  const fb::TargetT* t = plan.target.get();
  std::string s = fmt::format("plan \"{}\" dialect {} schema {}\n", plan.model_name, plan.dialect,
                              plan.schema_version);
  if (t) {
    s += fmt::format("target \"{}\" cores {} L1 {} B budget {} B, L2 {} B reserved {} B, L3 {} B\n",
                     t->name, t->cores, t->l1_bytes, t->l1_budget_bytes, t->l2_bytes,
                     t->l2_reserved_bytes, t->l3_bytes);
  }
  s += fmt::format("input %{} outputs %{}\n", plan.input, fmt::join(plan.outputs, " %"));
  if (const fb::OutputHeadsT* h = plan.heads.get()) {
    s += fmt::format("heads steering={} collision={} sigmoid={}\n", h->steering_index,
                     h->collision_index, h->collision_sigmoid ? 1 : 0);
  }
  for (std::size_t i = 0; i < plan.tensors.size(); ++i)
    s += tensor_text(static_cast<int>(i), *plan.tensors[i]);
  s += fmt::format("weights {} B\n", plan.weights_bytes);
  for (std::size_t i = 0; i < plan.nodes.size(); ++i)
    s += node_text(static_cast<int>(i), *plan.nodes[i]);
  s += fmt::format("total {} cycles, L1 peak {} B, L2 peak {} B, L3 {} B\n", plan.total_cycles,
                   plan.l1_peak_bytes, plan.l2_peak_bytes, plan.l3_bytes);
  for (const auto& r : plan.memory_map) {
    s += fmt::format("region {} {} \"{}\" offset {} bytes {} nodes {}..{}\n",
                     fb::EnumNameRegionKind(r->kind), fb::EnumNameMemLevel(r->level), r->name,
                     r->offset, r->bytes, r->first_use, r->last_use);
  }
  if (!plan.post_nodes.empty()) {
    // The report's one-line descriptions read the packed form.
    const std::vector<uint8_t> bytes = pack_plan(plan);
    for (const auto& p : backend::summarize_post_nodes(*fb::GetSizePrefixedPlan(bytes.data())))
      s += fmt::format("post {} {}\n", p.kind, p.parameters);
    s += fmt::format("post mode {}\n", fb::EnumNamePerceptionMode(plan.post_mode));
  }
  return s;
}

std::string graph_pass_text(std::string_view pass, const ir::Graph& graph) {
  return fmt::format("// IR after pass '{}'\n{}", pass, ir::to_text(graph));
}

std::string backend_pass_text(std::string_view pass, const backend::Compilation& c) {
  if (pass == "check-graph") return graph_pass_text(pass, *c.graph);
  if (pass == "place-memory") {
    return fmt::format("// memory after pass '{}'\n{}", pass, placement_text(*c.graph, c.memory));
  }
  if (pass == "tile") {
    return fmt::format("// tiles after pass '{}'\n{}", pass, tiling_text(*c.graph, c.tilings));
  }
  return fmt::format("// plan after pass '{}'\n{}", pass, plan_text(*c.plan));
}

}  // namespace wren::compiler
