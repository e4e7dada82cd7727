// One axis of a tiling: output ranges and the input ranges they read.
#pragma once

#include <vector>

namespace wren::backend::tiling {

struct Span {
  int begin = 0, size = 0;
};

// [0, n) in tiles of t, the last one shorter when t does not divide n.
std::vector<Span> split_even(int n, int t);

// Input rows (or columns) an output range reads, clipped to the tensor; the
// clipped part becomes the tile's own padding. A size <= 0 means the range
// reads no input at all (it lies wholly in the padding): not a valid tile.
struct Extent {
  int begin = 0, size = 0, pad_lo = 0, pad_hi = 0;
};

// A sliding window along one axis. Dilation d spaces the kernel's taps d
// apart, so a window spans (kernel - 1) * d + 1 inputs.
struct Window {
  int kernel = 1, stride = 1, pad_lo = 0, dilation = 1;
  int span() const { return (kernel - 1) * dilation + 1; }
};

Extent window_extent(Span out, const Window& w, int in_size);

// What an element-wise op reads: exactly the positions it writes.
Extent identity_extent(Span out);

}  // namespace wren::backend::tiling
