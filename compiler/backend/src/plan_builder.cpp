#include "wren/backend/plan_builder.h"

#include <algorithm>
#include <cstring>

#include "wren/backend/cycle_model.h"
#include "wren/base/error.h"
#include "wren/schema/plan_params.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

uint64_t align_up(uint64_t v, uint64_t a) {
  return (v + a - 1) / a * a;
}

template <class T>
void append_bytes(std::vector<uint8_t>& blob, std::size_t at, const std::vector<T>& values) {
  if (values.empty()) return;
  std::memcpy(blob.data() + at, values.data(), values.size() * sizeof(T));
}

fb::OpParamsUnion to_union(const ir::OpParams& p) {
  fb::OpParamsUnion u;
  std::visit([&](const auto& v) { u.Set(plan_params::to_fb(v)); }, p);
  return u;
}

std::unique_ptr<fb::TargetT> target_table(const Target& target) {
  auto t = std::make_unique<fb::TargetT>();
  t->name = target.name;
  t->cores = target.cores;
  t->cluster_hz = target.cluster_hz;
  t->fc_hz = target.fc_hz;
  t->l1_bytes = target.l1_bytes;
  t->l1_budget_bytes = target.l1_budget_bytes;
  t->l2_bytes = target.l2_bytes;
  t->l2_reserved_bytes = target.l2_reserved_bytes;
  t->l3_bytes = target.l3_bytes;
  t->description_toml = target.toml_text;
  return t;
}

void add_tensors(fb::PlanT& plan, const ir::Graph& g, const MemoryPlacement& mem) {
  const int n = static_cast<int>(g.ops.size());
  for (std::size_t t = 0; t < g.tensors.size(); ++t) {
    const ir::Tensor& src = g.tensors[t];
    auto ft = std::make_unique<fb::TensorT>();
    ft->name = src.name;
    ft->h = src.shape.h, ft->w = src.shape.w, ft->c = src.shape.c;
    ft->dtype = plan_params::to_fb(src.dtype);
    ft->scale = src.scale;
    ft->channel_scales = src.channel_scales;
    ft->copies = src.copies;
    ft->level = mem.tensor_lives_in_l3(static_cast<int>(t)) ? fb::MemLevel::l3 : fb::MemLevel::l2;
    ft->bytes = static_cast<uint32_t>(tensor_bytes(src));
    ft->offset = mem.tensor_offset(static_cast<int>(t));
    ft->first_use = static_cast<int>(t) == g.input ? -1 : mem.lifetimes[t].first;
    const bool is_output =
        std::find(g.outputs.begin(), g.outputs.end(), static_cast<int>(t)) != g.outputs.end();
    ft->last_use = is_output ? n : mem.lifetimes[t].last;
    plan.tensors.push_back(std::move(ft));
  }
}

// Each node's segment starts 16-byte aligned in the blob; returns the offsets.
std::vector<uint64_t> add_weights(fb::PlanT& plan, const ir::Graph& g, const MemoryPlacement& mem) {
  const int n = static_cast<int>(g.ops.size());
  std::vector<uint64_t> blob_offset(static_cast<std::size_t>(n), 0);
  uint64_t blob_size = 0;
  for (int i = 0; i < n; ++i) {
    blob_offset[static_cast<std::size_t>(i)] = blob_size;
    blob_size = align_up(blob_size + mem.layouts[static_cast<std::size_t>(i)].bytes, 16);
  }
  plan.weights.assign(blob_size, 0);
  for (int i = 0; i < n; ++i) {
    const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
    const ParamLayout& l = mem.layouts[static_cast<std::size_t>(i)];
    if (l.bytes == 0) continue;
    const std::size_t base = blob_offset[static_cast<std::size_t>(i)];
    append_bytes(plan.weights, base + l.weights_offset, op.weights);
    if (l.requant_channels > 0) {
      append_bytes(plan.weights, base + l.mul_offset, op.rq.mul);
      append_bytes(plan.weights, base + l.add_offset, op.rq.add);
    }
    append_bytes(plan.weights, base + l.bias_offset, op.bias);
  }
  plan.weights_bytes = static_cast<uint32_t>(blob_size);
  return blob_offset;
}

// Segment and L3 prefetch of node i; returns the prefetch's cycles (0: none).
double add_segment(fb::NodeT& node, int i, const Target& target, const MemoryPlacement& mem,
                   uint64_t blob_offset) {
  const std::size_t k = static_cast<std::size_t>(i);
  const ParamLayout& l = mem.layouts[k];
  if (l.bytes == 0) return 0;
  const PlannedBuffer& buf = mem.l2[static_cast<std::size_t>(mem.segment_buffer[k])];
  auto seg = std::make_unique<fb::ParamSegmentT>();
  seg->blob_offset = static_cast<uint32_t>(blob_offset);
  seg->bytes = l.bytes;
  seg->weights_offset = l.weights_offset, seg->weights_bytes = l.weights_bytes;
  seg->mul_offset = l.mul_offset, seg->add_offset = l.add_offset;
  seg->requant_bytes = l.requant_bytes;
  seg->bias_offset = l.bias_offset, seg->bias_bytes = l.bias_bytes;
  const bool streamed = mem.in_l3[k];
  seg->level = streamed ? fb::MemLevel::l3 : fb::MemLevel::l2;
  seg->level_offset = static_cast<uint32_t>(streamed ? mem.l3_offset[k] : buf.offset);
  seg->exec_l2_offset = static_cast<uint32_t>(buf.offset);
  double l3 = 0;
  if (streamed) {
    const Transfer t{MemLevel::l3,
                     seg->level_offset,
                     MemLevel::l2,
                     seg->exec_l2_offset,
                     l.bytes,
                     1,
                     0,
                     0,
                     1,
                     0,
                     0};
    node.l3_prefetch.push_back(plan::to_fb(t));
    l3 = transfer_cycles(target.l3_l2, t);
  }
  node.segment = std::move(seg);
  return l3;
}

void add_memory_map(fb::PlanT& plan, const ir::Graph& g, const MemoryPlacement& mem) {
  const int n = static_cast<int>(g.ops.size());
  const auto add_region = [&](const PlannedBuffer& b, fb::RegionKind kind, fb::MemLevel level,
                              uint64_t offset) {
    auto r = std::make_unique<fb::MemoryRegionT>();
    r->name = b.name, r->kind = kind, r->level = level;
    r->offset = static_cast<uint32_t>(offset), r->bytes = static_cast<uint32_t>(b.bytes);
    r->first_use = b.first_use, r->last_use = b.last_use;
    plan.memory_map.push_back(std::move(r));
  };
  for (std::size_t t = 0; t < g.tensors.size(); ++t) {
    if (mem.tensor_buffer[t] >= 0) {
      const PlannedBuffer& b = mem.l2[static_cast<std::size_t>(mem.tensor_buffer[t])];
      add_region(b, fb::RegionKind::activation, fb::MemLevel::l2, b.offset);
    } else if (mem.tensor_lives_in_l3(static_cast<int>(t))) {
      const PlannedBuffer b{g.tensors[t].name, tensor_bytes(g.tensors[t]), mem.lifetimes[t].first,
                            mem.lifetimes[t].last, mem.tensor_l3_offset[t]};
      add_region(b, fb::RegionKind::activation, fb::MemLevel::l3, b.offset);
    }
  }
  for (std::size_t i = 0; i < mem.band_input.size(); ++i) {
    std::vector<int> staging = mem.band_input[i];
    staging.push_back(mem.band_output[i]);
    for (int bi : staging) {
      if (bi < 0) continue;
      const PlannedBuffer& b = mem.l2[static_cast<std::size_t>(bi)];
      add_region(b, fb::RegionKind::activation_staging, fb::MemLevel::l2, b.offset);
    }
  }
  for (int i = 0; i < n; ++i) {
    const int bi = mem.segment_buffer[static_cast<std::size_t>(i)];
    if (bi < 0) continue;
    const PlannedBuffer& b = mem.l2[static_cast<std::size_t>(bi)];
    if (mem.in_l3[static_cast<std::size_t>(i)]) {
      add_region(b, fb::RegionKind::weights_staging, fb::MemLevel::l2, b.offset);
      PlannedBuffer whole = b;
      whole.name = g.ops[static_cast<std::size_t>(i)].name + ".params";
      whole.first_use = 0, whole.last_use = n - 1;
      add_region(whole, fb::RegionKind::weights, fb::MemLevel::l3,
                 mem.l3_offset[static_cast<std::size_t>(i)]);
    } else {
      add_region(b, fb::RegionKind::weights, fb::MemLevel::l2, b.offset);
    }
  }
}

}  // namespace

// Cycle estimates are computed in double from the target's costs; a target
// with absurd costs must fail here rather than overflow the conversion (UB).
uint64_t rounded_cycles(double cycles) {
  if (!(cycles >= 0.0 && cycles < 0x1p62)) {
    fail(ErrorCode::invalid_config,
         "cycle estimate {} out of range: check the target's cost and DMA numbers", cycles);
  }
  return static_cast<uint64_t>(cycles + 0.5);
}

std::unique_ptr<fb::NodeT> tiled_node(const ir::Op& op, const LayerTiling& tiling) {
  auto node = std::make_unique<fb::NodeT>();
  node->name = op.name;
  node->op = static_cast<fb::OpType>(op.type);
  node->kernel = static_cast<uint8_t>(tiling.kernel);
  node->params = to_union(op.params);
  node->inputs = op.inputs;
  node->output = op.output;
  node->tile_out_rows = tiling.shape.out_rows;
  node->tile_out_cols = tiling.shape.out_cols;
  node->tile_out_chs = tiling.shape.out_chs;
  node->tile_in_chs = tiling.shape.in_chs;
  node->l1_bytes = tiling.l1_bytes;
  node->double_buffered = tiling.double_buffered;
  node->macs = static_cast<uint64_t>(op.macs());
  node->source_nodes = op.source_nodes;
  for (const Tile& tile : tiling.tiles) {
    auto ft = std::make_unique<fb::TileT>();
    ft->slot = tile.slot;
    ft->out_row_begin = tile.out_row_begin, ft->out_rows = tile.out_rows;
    ft->out_col_begin = tile.out_col_begin, ft->out_cols = tile.out_cols;
    ft->out_ch_begin = tile.out_ch_begin, ft->out_chs = tile.out_chs;
    ft->in_row_begin = tile.in_row_begin, ft->in_rows = tile.in_rows;
    ft->in_col_begin = tile.in_col_begin, ft->in_cols = tile.in_cols;
    ft->in_ch_begin = tile.in_ch_begin, ft->in_chs = tile.in_chs;
    ft->in_ch_first = tile.in_ch_first, ft->in_ch_last = tile.in_ch_last;
    ft->params = to_union(tile.params);
    for (const L1Buffer& b : tile.buffers) {
      auto fbuf = std::make_unique<fb::L1BufferT>();
      fbuf->kind = static_cast<fb::BufferKind>(b.kind);
      fbuf->offset = b.offset, fbuf->bytes = b.bytes, fbuf->slot = b.slot;
      fbuf->bytes_per_core = b.bytes_per_core;
      ft->buffers.push_back(std::move(fbuf));
    }
    for (const Transfer& t : tile.dma_in) ft->dma_in.push_back(plan::to_fb(t));
    for (const Transfer& t : tile.dma_out) ft->dma_out.push_back(plan::to_fb(t));
    ft->cycles = std::make_unique<fb::TileCyclesT>();
    ft->cycles->compute = rounded_cycles(tile.time.compute);
    ft->cycles->dma_in = rounded_cycles(tile.time.dma_in);
    ft->cycles->dma_out = rounded_cycles(tile.time.dma_out);
    node->tiles.push_back(std::move(ft));
  }
  for (const TiledBand& band : tiling.bands) {
    auto fband = std::make_unique<fb::L3BandT>();
    fband->first_tile = band.first_tile, fband->tiles = band.tiles;
    for (const Transfer& t : band.load) fband->load.push_back(plan::to_fb(t));
    for (const Transfer& t : band.store) fband->store.push_back(plan::to_fb(t));
    fband->cycles = rounded_cycles(band.l3_cycles);
    node->l3_bands.push_back(std::move(fband));
  }
  return node;
}

std::unique_ptr<fb::PlanT> build_plan(const ir::Graph& g, const ir::OutputHeads& heads,
                                      const Target& target, const MemoryPlacement& mem,
                                      const std::vector<LayerTiling>& tilings,
                                      std::string_view tiler) {
  const int n = static_cast<int>(g.ops.size());
  WREN_ASSERT(tilings.size() == g.ops.size());
  auto plan = std::make_unique<fb::PlanT>();
  plan->schema_version = kPlanSchemaVersion;
  plan->producer = "wren 0.1.0";
  plan->model_name = g.name;
  plan->dialect = ir::dialect_name(g.dialect);
  plan->tiler = tiler;
  plan->target = target_table(target);
  plan->input = g.input;
  plan->outputs = g.outputs;
  plan->heads = std::make_unique<fb::OutputHeadsT>();
  plan->heads->steering_index = heads.steering_index;
  plan->heads->collision_index = heads.collision_index;
  plan->heads->collision_sigmoid = heads.collision_sigmoid;
  add_tensors(*plan, g, mem);
  const std::vector<uint64_t> blob_offset = add_weights(*plan, g, mem);

  std::vector<double> node_cycles, l3_cycles;
  uint32_t l1_peak = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const ir::Op& op = g.ops[k];
    const LayerTiling& tiling = tilings[k];
    std::unique_ptr<fb::NodeT> node = tiled_node(op, tiling);
    const double l3 = add_segment(*node, i, target, mem, blob_offset[k]);
    if (mem.layouts[k].requant_channels > 0) {
      node->requant = std::make_unique<fb::RequantInfoT>();
      node->requant->shift = op.rq.shift;
      node->requant->lo = op.rq.lo;
      node->requant->hi = op.rq.hi;
      node->requant->channels = mem.layouts[k].requant_channels;
      node->requant->param_bits = static_cast<uint8_t>(op.requant_param_bits);
      node->requant->minus_one = op.rq.minus_one;
    }
    l1_peak = std::max(l1_peak, tiling.l1_bytes);
    node->cycles = std::make_unique<fb::NodeCyclesT>();
    node->cycles->compute = rounded_cycles(tiling.compute_cycles);
    node->cycles->dma_in = rounded_cycles(tiling.dma_in_cycles);
    node->cycles->dma_out = rounded_cycles(tiling.dma_out_cycles);
    node->cycles->l3 = rounded_cycles(l3);
    node_cycles.push_back(static_cast<double>(rounded_cycles(tiling.total_cycles)));
    l3_cycles.push_back(static_cast<double>(node->cycles->l3));
    plan->nodes.push_back(std::move(node));
  }
  // Each node's total includes the stall waiting for its own L3 prefetch,
  // which overlaps the previous node: sum of totals == network_cycles().
  uint64_t total = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double previous = i > 0 ? node_cycles[k - 1] : 0;
    const uint64_t stall = rounded_cycles(std::max(0.0, l3_cycles[k] - previous));
    fb::NodeCyclesT& c = *plan->nodes[k]->cycles;
    c.total = rounded_cycles(node_cycles[k]) + stall;
    // Row bands stage L3 serially with their tiles: L3-bound when that time
    // exceeds both compute and tile DMA.
    uint64_t band_l3 = 0;
    for (const auto& band : plan->nodes[k]->l3_bands) band_l3 += band->cycles;
    const bool l3_bound = stall > 0 || band_l3 > std::max(c.compute, c.dma_in + c.dma_out);
    c.bound = l3_bound ? fb::Bound::l3
                       : (c.dma_in + c.dma_out > c.compute ? fb::Bound::dma : fb::Bound::compute);
    total += c.total;
  }
  WREN_ASSERT(total == rounded_cycles(network_cycles(node_cycles, l3_cycles)));
  plan->total_cycles = total;
  plan->l1_peak_bytes = l1_peak;
  plan->l2_peak_bytes = static_cast<uint32_t>(mem.l2_peak);
  plan->l3_bytes = static_cast<uint32_t>(mem.l3_bytes);
  add_memory_map(*plan, g, mem);
  return plan;
}

}  // namespace wren::backend
