// The "place-memory" pass: where every tensor and every node's constant data
// lives. Each node's constant data gets its segment layout (param_layout);
// activations are placed in L2 from their lifetimes, weights stay resident in
// L2 when everything fits, else the largest segments move to L3 one at a
// time and are streamed into double-buffered L2 staging buffers. When the
// activations alone still exceed L2, the largest tensor alive where L2 peaks
// moves to L3 (its producer and readers then run in row bands, l3_bands.h)
// or, when that is a band's staging buffer, its layer's bands are halved;
// a plan that fits L2 is never changed by this.
#pragma once

#include <cstdint>
#include <vector>

#include "wren/backend/memory_planner.h"
#include "wren/backend/target.h"
#include "wren/backend/tiler.h"
#include "wren/ir/ir.h"

namespace wren::backend {

// Bytes of a tensor (shape x element size).
uint64_t tensor_bytes(const ir::Tensor& tensor);

struct Lifetime {
  int first = 0, last = -1;  // nodes; last < first: unused
};

// First and last node reading or writing each tensor; the graph input starts
// at node 0 and the graph outputs live to the last node.
std::vector<Lifetime> tensor_lifetimes(const ir::Graph& graph);

struct MemoryPlacement {
  std::vector<ParamLayout> layouts;  // op -> its segment's layout (bytes 0: none)
  std::vector<Lifetime> lifetimes;   // tensor id -> tensor_lifetimes()
  std::vector<PlannedBuffer> l2;     // activations, resident weights, staging
  std::vector<int> tensor_buffer;    // tensor id -> index in l2 (-1: unused)
  std::vector<int> segment_buffer;   // op -> index in l2 (resident or staging), -1: none
  std::vector<bool> in_l3;           // op -> segment streamed from L3
  std::vector<uint64_t> l3_offset;   // op -> offset in L3
  uint64_t l2_peak = 0, l3_bytes = 0;
  // Activations in L3 (empty vectors when none: every tensor in L2).
  std::vector<bool> tensor_in_l3;            // tensor id -> lives in L3
  std::vector<uint64_t> tensor_l3_offset;    // tensor id -> offset in L3
  std::vector<int> band_rows;                // op -> output rows per band (0: not banded)
  std::vector<std::vector<int>> band_input;  // op -> per input, its L2 staging buffer (-1: none)
  std::vector<int> band_output;              // op -> its output's L2 staging buffer (-1: none)
  uint64_t l3_activation_bytes = 0;          // L3 bytes of activations (after the weights)

  // Offset of a tensor in its level (0 for a tensor no node uses).
  uint32_t tensor_offset(int tensor) const;
  bool tensor_lives_in_l3(int tensor) const {
    return !tensor_in_l3.empty() && tensor_in_l3[static_cast<std::size_t>(tensor)];
  }
  int rows_per_band(int op) const {
    return band_rows.empty() ? 0 : band_rows[static_cast<std::size_t>(op)];
  }
};

// Where weights start: resident in L2 while they fit (wren), or all in L3,
// each layer's staged into L2 while the previous one runs (DORY).
enum class WeightHome : uint8_t { l2_first, l3 };

// Throws Error(does_not_fit) when the network exceeds L2 with every weight in
// L3, or when the weights exceed L3, naming the network and by how much.
MemoryPlacement place_memory(const ir::Graph& graph, const Target& target,
                             WeightHome weights = WeightHome::l2_first);

}  // namespace wren::backend
