// The candidate space of a layer: each dimension's tile sizes from what
// its descriptor declares (TilingDims).
#pragma once

#include <vector>

#include "op_descriptor.h"

namespace wren::backend::tiling {

// ceil(n / parts) for every number of parts, rounded up to `multiple` once
// larger than it, distinct, largest first: the sizes that tile n with a
// different number of tiles.
std::vector<int> distinct_tile_sizes(int n, int multiple);

// Input-channel tile sizes: the whole, then halves, quarters, ... (multiples
// of 4), so that partial sums stay few.
std::vector<int> input_channel_tile_sizes(int n);

TileSpace make_tile_space(const TilingDims& dims, std::vector<kernels::KernelId> kernels);

}  // namespace wren::backend::tiling
