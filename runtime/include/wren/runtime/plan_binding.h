// The bind phase: a verified plan turned into plain, fully checked structs
// that the run phase executes without further checks and without allocation.
//
//   LoadedPlan plan = load_plan_file("net.wplan");   // flatbuffers Verifier, id, version
//   Memories mem(plan_arena_sizes(plan));
//   BoundPlan bound = bind_plan(plan, {.cores = 8}, mem);  // every offset, size and id checked
//
// What bind_plan() proves (anything else is a one-line Error(invalid_plan)
// naming the node, tile and field):
// - the plan's own contract (plan.fbs): target.cores is 1..8, every tile
//   buffer lies inside target.l1_budget_bytes, every tensor, L2 segment and
//   L2 side of a transfer inside the data area of l2_bytes - l2_reserved_bytes;
// - every tensor has the bytes its shape and dtype need;
//   every node's inputs/output are tensors whose shapes match its params;
// - every kernel id is in kernels::kKernelTable, runs the node's op, and (for
//   convolutions) supports the node's and each tile's params;
// - every node and tile params pass kernels::validate_*, and the tile params
//   have the op type and dtypes of the node (int32 only for partial sums);
// - every parameter segment lies inside the weights blob, its parts inside
//   the segment, its copy inside its level and its execution copy inside L2,
//   and its requantization passes kernels::validate_requant;
// - every tile buffer (64-bit arithmetic) is aligned for its element type,
//   does not overlap the tile's other buffers, and has at least the bytes
//   the tile params need (im2col: bytes_per_core >= the kernel's scratch
//   size for the tile, for each of the target's cores);
// - every DMA transfer is non-empty, goes the planned direction
//   (tile in: L2 -> L1, tile out: L1 -> L2, prefetch and band load: L3 -> L2,
//   band store: L2 -> L3) and lies inside both arenas
//   (runtime::validate_transfer);
// - a tensor in L3 lies inside L3 after the weights' copies; a node touching
//   one has bands covering its tiles in order, each band load's L3 bytes
//   inside an L3 input of the node and each store's inside its L3 output.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "wren/kernels/add.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/conv2d_maxpool.h"
#include "wren/kernels/kernel_call.h"
#include "wren/kernels/kernel_id.h"
#include "wren/kernels/linear.h"
#include "wren/kernels/pool.h"
#include "wren/runtime/dma_transfer.h"
#include "wren/runtime/memory.h"
#include "wren/schema/plan_reader.h"

namespace wren::runtime {

using kernels::KernelParams;

using plan::buffer_kind_name;
using plan::BufferKind;
using plan::kNumBufferKinds;

struct BoundBuffer {
  bool present = false;
  uint32_t offset = 0;  // in L1
  uint32_t bytes = 0;
  uint32_t bytes_per_core = 0;  // im2col only
};

struct BoundTile {
  KernelParams params;
  std::array<BoundBuffer, kNumBufferKinds> buffers{};
  bool in_ch_first = true;
  bool in_ch_last = true;
  int requant_channels = 0;  // entries of mul and add in the requant buffer
  // Into BoundNode::tile_transfers.
  uint32_t dma_in_begin = 0, dma_in_count = 0;
  uint32_t dma_out_begin = 0, dma_out_count = 0;
  uint64_t macs = 0;
  // Double buffering as the plan's buffers allow it: the tile's dma_in may
  // be issued before the previous tile computes (it writes none of that
  // tile's buffers); else it is issued after the previous tile's dma_out.
  bool dma_in_early = true;
  // The tile writes the buffer the previous tile's dma_out reads: that copy
  // must complete before this tile computes.
  bool wait_previous_out = false;

  const BoundBuffer& buffer(BufferKind kind) const {
    return buffers[static_cast<std::size_t>(kind)];
  }
};

struct BoundSegment {
  bool present = false;
  uint32_t blob_offset = 0, bytes = 0;
  uint32_t weights_offset = 0, weights_bytes = 0;
  uint32_t mul_offset = 0, add_offset = 0, requant_bytes = 0;
  uint32_t bias_offset = 0, bias_bytes = 0;
  MemLevel level = MemLevel::l2;
  uint32_t level_offset = 0;
  uint32_t exec_l2_offset = 0;
};

struct BoundRequant {
  bool present = false;
  int shift = 0;
  int32_t lo = 0, hi = 255;
  int channels = 0;
  bool minus_one = false;  // divisor 2^shift - 1 (kernels::Requant::minus_one)
};

struct BoundTensor {
  std::string name;
  int h = 0, w = 0, c = 0;
  kernels::DType dtype = kernels::DType::u8;
  double scale = 0;
  std::vector<double> channel_scales;  // per channel (c entries), or empty: `scale` for all
  int copies = 1;                      // stored channels per logical channel (they sum)
  MemLevel level = MemLevel::l2;       // L2, or L3 (its nodes then run in row bands)
  uint32_t offset = 0;                 // in its level
  uint32_t bytes = 0;

  double scale_of(int channel) const {
    return channel_scales.empty() ? scale : channel_scales.at(static_cast<std::size_t>(channel));
  }
};

// Tiles [first_tile, first_tile + tiles) of a node with an L3 input or
// output: `load` (L3 -> L2) before them, `store` (L2 -> L3) after them.
struct BoundBand {
  uint32_t first_tile = 0, tiles = 0;
  std::vector<DmaTransfer> load, store;
};

struct BoundNode {
  std::string name;
  kernels::OpKind op = kernels::OpKind::conv2d;
  kernels::KernelId kernel = kernels::KernelId::count;
  KernelParams params;  // the whole layer
  std::vector<int> inputs;
  int output = -1;
  BoundRequant requant;
  BoundSegment segment;
  std::vector<DmaTransfer> l3_prefetch;
  std::vector<BoundTile> tiles;
  std::vector<DmaTransfer> tile_transfers;
  std::vector<BoundBand> bands;  // empty: every tensor of the node in L2
  uint64_t macs = 0;             // as the plan states
};

struct BindOptions {
  int cores = 8;  // emulated cores the executor will fork (1..the target's cores)
};

inline constexpr int kMaxTargetCores = 8;

struct BoundPlan {
  std::string model_name;
  std::string dialect;
  ArenaSizes arenas;  // the target's L1, L2, L3 sizes
  int target_cores = 0;
  uint32_t l1_budget_bytes = 0;  // tile buffers lie in [0, this)
  uint32_t l2_data_bytes = 0;    // L2 minus its reserved part: tensors and segments in [0, this)
  std::vector<BoundTensor> tensors;
  std::vector<BoundNode> nodes;
  int input = -1;
  std::vector<int> outputs;
  int steering_index = 0, collision_index = 1;
  bool collision_sigmoid = true;
  std::vector<uint8_t> weights;  // the plan's weights blob
};

// The target's arena sizes, bounded so that a corrupt plan cannot make the
// host allocate gigabytes (L1 <= 16 MiB, L2 <= 64 MiB, L3 <= 256 MiB).
ArenaSizes plan_arena_sizes(const LoadedPlan& plan);

// The target's cores, 1..kMaxTargetCores (Error(invalid_plan) otherwise):
// what an executor runs when not told otherwise.
int plan_target_cores(const LoadedPlan& plan);

// `memories` must have plan_arena_sizes(plan); transfers are checked against it.
BoundPlan bind_plan(const LoadedPlan& plan, const BindOptions& options, const Memories& memories);

// The decode quanta a float_ptq plan carries in its output tensor's scales,
// in DecodeParams' convention; nullopt when the plan does not know them (the
// integer dialects: their manifest gives the quantum).
struct OutputQuanta {
  float steering = 0.0f;   // LSB of the steering output
  float collision = 0.0f;  // LSB of the collision output; 0 when equal to `steering`
};
std::optional<OutputQuanta> output_quanta(const BoundPlan& plan);

}  // namespace wren::runtime
