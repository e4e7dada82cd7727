// The tiler: for one layer, the tile sizes over output rows, columns, output
// channels and input channels (int32 partial sums), the kernel variant, the
// L1 layout of every (double-buffered) buffer and the DMA transfers of every
// tile. It enumerates candidate tile shapes whose buffers fit the L1 budget,
// costs each under the cycle model (each candidate kernel variant from
// kernels::conv2d_candidates), and keeps the cheapest. Unlike DORY, which
// maximises L1 occupancy under heuristics, the objective is modelled time;
// DORY's preferences (rows a multiple of the cores, channels a multiple of 4)
// emerge from split_range() imbalance and the 4x2 leftover costs.
//
// Tile order: output-channel tiles outermost, then row and column tiles, then
// input-channel tiles innermost, so that partial sums complete before the
// next output tile. A buffer whose content is the same as the one already
// resident (input reused across output-channel tiles, weights reused across
// spatial tiles) is not transferred again. Kinds loaded more than once get
// two slots (double buffering); kinds loaded once get one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wren/backend/cycle_model.h"
#include "wren/backend/target.h"
#include "wren/ir/ir.h"
#include "wren/kernels/kernel_id.h"

namespace wren::backend {

using plan::buffer_kind_name;
using plan::BufferKind;

struct L1Buffer {
  BufferKind kind = BufferKind::input;
  uint32_t offset = 0;
  uint32_t bytes = 0;
  uint8_t slot = 0;
  uint32_t bytes_per_core = 0;  // im2col only
};

struct Tile {
  uint8_t slot = 0;  // output slot
  int out_row_begin = 0, out_rows = 0, out_col_begin = 0, out_cols = 0;
  int out_ch_begin = 0, out_chs = 0;
  int in_row_begin = 0, in_rows = 0, in_col_begin = 0, in_cols = 0;
  int in_ch_begin = 0, in_chs = 0;
  bool in_ch_first = true, in_ch_last = true;
  ir::OpParams params;  // the kernel's params for this tile
  std::vector<L1Buffer> buffers;
  std::vector<Transfer> dma_in;
  std::vector<Transfer> dma_out;
  TileTime time;
};

// Where a node's constant data sits inside its parameter segment (schema
// ParamSegment): weights, requant mul, requant add, bias, 8-byte aligned.
struct ParamLayout {
  uint32_t weights_offset = 0, weights_bytes = 0;
  uint32_t mul_offset = 0, add_offset = 0, requant_bytes = 0;  // bytes of each of mul, add
  int requant_channels = 0;                                    // 0: no requant
  uint32_t bias_offset = 0, bias_bytes = 0;
  uint32_t bytes = 0;  // whole segment
};
ParamLayout param_layout(const ir::Op& op);

// L2 addresses the tile DMA reads and writes.
struct LayerPlacement {
  std::vector<uint32_t> input_l2_offsets;  // one per op input
  uint32_t output_l2_offset = 0;
  uint32_t params_l2_offset = 0;  // segment start while the node runs
};

struct TileShape {
  int out_rows = 0, out_cols = 0, out_chs = 0, in_chs = 0;
};

struct LayerTiling {
  kernels::KernelId kernel = kernels::KernelId::count;
  TileShape shape;
  std::vector<Tile> tiles;
  uint32_t l1_bytes = 0;  // end of the last L1 buffer
  double compute_cycles = 0, dma_in_cycles = 0, dma_out_cycles = 0;
  double total_cycles = 0;      // pipeline_cycles() (serial_cycles() if single-buffered)
  bool double_buffered = true;  // false: each tile's transfers wait for the previous compute
  int candidates_tried = 0;
};

// Tiles op `op_index` of `graph`; throws Error(does_not_fit) naming the layer
// and the minimum L1 bytes any tiling needs against the budget.
LayerTiling tile_layer(const ir::Graph& graph, int op_index, const Target& target,
                       const LayerPlacement& placement);

}  // namespace wren::backend
