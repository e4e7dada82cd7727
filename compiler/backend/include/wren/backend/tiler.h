// The tiler: for one layer, the tile sizes over output rows, columns, output
// channels and input channels (int32 partial sums), the kernel variant, the
// L1 layout of every (double-buffered) buffer and the DMA transfers of every
// tile.
//
// It is three parts (src/tiling/), because new ops and a second search
// strategy are what the tiler gains next: an op is one descriptor file and
// one entry of descriptor_table.cpp, a policy touches neither.
// - an op descriptor per op family (conv2d, conv2d_maxpool, pool, add,
//   linear) states what only the op knows: which dimensions it tiles and in
//   what multiples, the input extent of an output range (halo, stride,
//   kernel, dilation), its L1 buffer sizes, its weight slice per tile, its
//   per-tile kernel parameters and their cycle-model cost;
// - the generic engine turns one candidate into a tiling: L1 layout, one or
//   two slots per buffer, activation DMA, load de-duplication, tile order and
//   pipeline (or serial) costing;
// - a TilingPolicy picks the candidate. The default, CheapestTimePolicy,
//   keeps the cheapest modelled time; unlike DORY, which maximises L1
//   occupancy under heuristics, DORY's preferences (rows a multiple of the
//   cores, channels a multiple of 4) then emerge from split_range()
//   imbalance and the 4x2 leftover costs. DoryPolicy (dory_policy.h)
//   reproduces DORY's rules instead, to compare the cycle model with DORY's
//   numbers like for like; it reads the layer's LayerFacts.
//
// Tile order: output-channel tiles outermost, then row and column tiles, then
// input-channel tiles innermost, so that partial sums complete before the
// next output tile. A buffer whose content is the same as the one already
// resident (input reused across output-channel tiles, weights reused across
// spatial tiles) is not transferred again. Kinds loaded more than once get
// two slots (double buffering); kinds loaded once get one.
#pragma once

#include <cstdint>
#include <optional>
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

// A band of output rows of a layer with an L3 input or output
// (l3_bands.h): its tiles, the L3 -> L2 copies of its input rows before
// them and the L2 -> L3 copy of its output rows after them.
struct TiledBand {
  int first_tile = 0, tiles = 0;
  std::vector<Transfer> load, store;
  double l3_cycles = 0;  // load + store, serial with the band's tiles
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
  bool policy_fallback = false;  // PolicyDecision::fallback
  std::vector<TiledBand> bands;  // empty: the layer reads and writes L2 tensors only
};

// One candidate tiling of a layer: tile sizes, kernel variant, and whether
// transfers overlap compute (two slots for buffers loaded more than once).
struct TileCandidate {
  TileShape shape;
  kernels::KernelId kernel = kernels::KernelId::count;
  bool double_buffer = true;
};

// What a rule-based policy (DORY's) states its rules in: the layer's op
// family and geometry, read from the op by the tiler (tiling/layer_facts.cpp),
// not by the policy. Sizes are the op's tensors' (conv2d_maxpool: the conv's).
enum class LayerFamily : uint8_t { conv, depthwise, grouped, conv_maxpool, pool, add, linear };

struct LayerFacts {
  LayerFamily family = LayerFamily::conv;
  int in_h = 1, in_w = 1, in_c = 1, out_h = 1, out_w = 1, out_c = 1;
  int k_h = 1, k_w = 1, stride_h = 1, stride_w = 1;
  int pad_top = 0, pad_bottom = 0, pad_left = 0, pad_right = 0;
  bool requant = false;         // per-channel (or per-tensor) requant parameters in L1
  int requant_param_bits = 64;  // their width (ir::Op::requant_param_bits)
  uint32_t l1_budget_bytes = 0;
  // A convolution of a 1-D network: DORY runs it on its 1-D kernels.
  bool conv1d = false;
  int dilation_w = 1;
  // The network's first layer (DORY's layer 0: its template runs it on the
  // im2col kernel even when it is 1x1).
  bool first_layer = false;
};

// The tile sizes a layer's descriptor allows, each list largest (the whole
// dimension) first.
struct TileSpace {
  LayerFacts facts;
  std::vector<kernels::KernelId> kernels;  // best guess first
  std::vector<int> out_rows, out_cols, out_chs;
  // Empty when the input channels are the output channels' (depthwise,
  // pooling, add): a candidate's in_chs is then its out_chs.
  std::vector<int> in_chs;
  // The in_chs after the first (the whole) are tried only when no candidate
  // with every input channel fits (linear layers: tile_layer() asks the
  // policy twice).
  bool split_in_chs_last_resort = false;

  // Kernels x rows x columns x output channels x input channels, nested in
  // that order; columns only the full width unless `split_cols`.
  std::vector<TileCandidate> candidates(bool split_cols, bool double_buffer) const;
};

struct CandidateCost {
  uint32_t l1_bytes = 0;
  double total_cycles = 0;  // LayerTiling::total_cycles
};

// What a policy may ask the generic engine about candidates of one layer.
class CandidateEvaluator {
 public:
  virtual ~CandidateEvaluator() = default;
  // The L1 bytes of its buffers; nothing when they exceed the budget or the
  // candidate is not a tiling of the layer. Builds no tiles (cheap).
  virtual std::optional<uint32_t> l1_bytes(const TileCandidate& c) = 0;
  // Its L1 bytes and modelled time; nothing when l1_bytes() has none.
  virtual std::optional<CandidateCost> evaluate(const TileCandidate& c) = 0;
  // A time evaluate() never undercuts, much cheaper to get (no tiles are
  // built); nothing when l1_bytes() has none.
  virtual std::optional<double> cycles_lower_bound(const TileCandidate& c) = 0;
};

struct PolicyDecision {
  TileCandidate chosen;
  int candidates_tried = 0;  // reported as LayerTiling::candidates_tried
  bool fallback = false;     // not by the policy's own rules (LayerTiling::policy_fallback)
};

// Chooses a layer's tiling among the candidates of its TileSpace. Policies
// know no op: everything op-specific is in the space and the evaluator.
class TilingPolicy {
 public:
  virtual ~TilingPolicy() = default;
  // Nothing when no candidate fits.
  virtual std::optional<PolicyDecision> choose(const TileSpace& space,
                                               CandidateEvaluator& eval) const = 0;
};

// Phases: double-buffered tiles of every row, column and channel size, then
// the same single-buffered (no transfer/compute overlap). In the first phase
// where some candidate fits, the cheapest modelled time wins, the first of
// equals on ties; candidates whose lower bound exceeds the best time found
// are not costed (same choice, a fraction of the work).
class CheapestTimePolicy final : public TilingPolicy {
 public:
  std::optional<PolicyDecision> choose(const TileSpace& space,
                                       CandidateEvaluator& eval) const override;
};

// Tiles op `op_index` of `graph` with `policy` (CheapestTimePolicy when not
// given); throws Error(does_not_fit) naming the layer and the minimum L1
// bytes any tiling needs against the budget.
LayerTiling tile_layer(const ir::Graph& graph, int op_index, const Target& target,
                       const LayerPlacement& placement);
LayerTiling tile_layer(const ir::Graph& graph, int op_index, const Target& target,
                       const LayerPlacement& placement, const TilingPolicy& policy);

}  // namespace wren::backend
