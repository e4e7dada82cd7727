// Private: the Isa::avx2 body of host_conv2d (conv2d_host_avx2.cpp).
#pragma once

#include <cstddef>

#include "wren/kernels/host/conv2d_host.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels::host::avx2 {

// Whether `p` uses the row layout (PackedConv2d::row_taps): few taps per
// kernel row (first layers), a map at least one block wide.
bool use_row_layout(const Conv2dParams& p);

// The largest k <= 8 such that every weight repeats over each group of k
// consecutive input channels (PackedConv2d::in_copies), else 1.
int repeated_input_copies(const Conv2dParams& p, const int8_t* weights_ohwi);

// packed.params with in_c / in_copies input channels: the convolution the
// products compute on the summed input.
Conv2dParams logical_params(const PackedConv2d& packed);

// Scratch bytes one core needs for `packed` (packed.isa == Isa::avx2).
std::size_t scratch_bytes(const PackedConv2d& packed);

// The output pixels (row-major over the map) of share `core` of `cores`:
// a balanced split of the 6-pixel blocks (per output row in the row layout).
Range split_pixels(const PackedConv2d& packed, int core, int cores);

// PackedConv2d::requant_table for `rq` (see prepare_requant).
void prepare_requant(PackedConv2d& packed, const RequantView& rq, bool acc_in);

// Output pixels `pixels` (row-major over the map) of the convolution,
// reading packed.weights16.
void conv2d_pixels(const KernelCtx& ctx, const PackedConv2d& packed, const Conv2dData& d,
                   Range pixels);

}  // namespace wren::kernels::host::avx2
