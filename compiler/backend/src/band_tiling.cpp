#include <algorithm>

#include "wren/backend/l3_bands.h"
#include "wren/backend/tile_pass.h"
#include "wren/base/error.h"

namespace wren::backend {
namespace {

// The inner policy restricted to one kernel (the node has one kernel id).
class SameKernelPolicy final : public TilingPolicy {
 public:
  SameKernelPolicy(const TilingPolicy& inner, kernels::KernelId kernel)
      : inner_(inner), kernel_(kernel) {}
  std::optional<PolicyDecision> choose(const TileSpace& space,
                                       CandidateEvaluator& eval) const override {
    if (std::find(space.kernels.begin(), space.kernels.end(), kernel_) == space.kernels.end())
      return std::nullopt;
    TileSpace same = space;
    same.kernels = {kernel_};
    return inner_.choose(same, eval);
  }

 private:
  const TilingPolicy& inner_;
  kernels::KernelId kernel_;
};

// `op` over one band: a one-op graph whose tensors are the band's rows.
ir::Graph band_graph(const ir::Graph& g, const ir::Op& op, const BandRows& band) {
  ir::Graph sub;
  sub.name = g.name, sub.dialect = g.dialect, sub.spatial_rank = g.spatial_rank;
  ir::Op o = op;
  o.inputs.clear();
  for (int id : op.inputs) {
    ir::Tensor t = g.tensor(id);
    t.shape.h = op.type == ir::OpType::add ? band.out_rows : band.in_rows;
    o.inputs.push_back(sub.add_tensor(std::move(t)));
  }
  ir::Tensor out = g.tensor(op.output);
  out.shape.h = band.out_rows;
  o.output = sub.add_tensor(std::move(out));
  o.params = band_params(g, op, band);
  sub.input = o.inputs.front();
  sub.outputs = {o.output};
  sub.ops.push_back(std::move(o));
  return sub;
}

Transfer copy(MemLevel src, uint64_t src_offset, MemLevel dst, uint64_t dst_offset,
              uint64_t bytes) {
  return Transfer{src,
                  static_cast<uint32_t>(src_offset),
                  dst,
                  static_cast<uint32_t>(dst_offset),
                  static_cast<uint32_t>(bytes),
                  1,
                  0,
                  0,
                  1,
                  0,
                  0};
}

}  // namespace

LayerTiling tile_layer_in_bands(const ir::Graph& graph, int op_index, const Target& target,
                                const MemoryPlacement& memory, const TilingPolicy& policy) {
  const std::size_t i = static_cast<std::size_t>(op_index);
  const ir::Op& op = graph.ops[i];
  const LayerPlacement whole = layer_placement(graph, op_index, memory);
  const std::vector<BandRows> bands = layer_bands(graph, op, memory.rows_per_band(op_index));
  const auto staging = [&](int buffer) {
    return memory.l2[static_cast<std::size_t>(buffer)].offset;
  };
  LayerTiling result;
  std::optional<SameKernelPolicy> same;
  for (const BandRows& band : bands) {
    const ir::Graph sub = band_graph(graph, op, band);
    LayerPlacement at = whole;
    TiledBand tb;
    for (std::size_t k = 0; k < op.inputs.size(); ++k) {
      const ir::Tensor& t = graph.tensor(op.inputs[k]);
      const int first_row = op.type == ir::OpType::add ? band.out_begin : band.in_begin;
      const int rows = op.type == ir::OpType::add ? band.out_rows : band.in_rows;
      const uint64_t row_offset = tensor_row_bytes(t) * static_cast<uint64_t>(first_row);
      const int buffer = memory.band_input[i][k];
      if (buffer < 0) {
        at.input_l2_offsets[k] = static_cast<uint32_t>(whole.input_l2_offsets[k] + row_offset);
        continue;
      }
      at.input_l2_offsets[k] = static_cast<uint32_t>(staging(buffer));
      tb.load.push_back(copy(MemLevel::l3, whole.input_l2_offsets[k] + row_offset, MemLevel::l2,
                             staging(buffer), tensor_row_bytes(t) * static_cast<uint64_t>(rows)));
    }
    const ir::Tensor& out = graph.tensor(op.output);
    const uint64_t out_offset = tensor_row_bytes(out) * static_cast<uint64_t>(band.out_begin);
    if (memory.band_output[i] < 0) {
      at.output_l2_offset = static_cast<uint32_t>(whole.output_l2_offset + out_offset);
    } else {
      at.output_l2_offset = static_cast<uint32_t>(staging(memory.band_output[i]));
      tb.store.push_back(copy(MemLevel::l2, at.output_l2_offset, MemLevel::l3,
                              whole.output_l2_offset + out_offset,
                              tensor_row_bytes(out) * static_cast<uint64_t>(band.out_rows)));
    }
    LayerTiling t =
        same ? tile_layer(sub, 0, target, at, *same) : tile_layer(sub, 0, target, at, policy);
    if (!same) {
      same.emplace(policy, t.kernel);
      result.kernel = t.kernel;
      result.shape = t.shape;
      result.double_buffered = t.double_buffered;
    }
    result.double_buffered = result.double_buffered && t.double_buffered;
    result.l1_bytes = std::max(result.l1_bytes, t.l1_bytes);
    result.compute_cycles += t.compute_cycles;
    result.dma_in_cycles += t.dma_in_cycles;
    result.dma_out_cycles += t.dma_out_cycles;
    for (const Transfer& x : tb.load) tb.l3_cycles += transfer_cycles(target.l3_l2, x);
    for (const Transfer& x : tb.store) tb.l3_cycles += transfer_cycles(target.l3_l2, x);
    result.total_cycles += t.total_cycles + tb.l3_cycles;
    result.candidates_tried += t.candidates_tried;
    result.policy_fallback = result.policy_fallback || t.policy_fallback;
    tb.first_tile = static_cast<int>(result.tiles.size());
    tb.tiles = static_cast<int>(t.tiles.size());
    for (Tile& tile : t.tiles) {
      tile.out_row_begin += band.out_begin;
      tile.in_row_begin += op.type == ir::OpType::add ? band.out_begin : band.in_begin;
      result.tiles.push_back(std::move(tile));
    }
    result.bands.push_back(std::move(tb));
  }
  return result;
}

}  // namespace wren::backend
