// Row bands of a layer whose input or output tensor lives in L3
// (docs/l3-activations.md): the layer runs as bands of output rows; each
// band's input rows (with the halo, padded only at the tensor's real
// borders) are staged L3 -> L2 and its output rows written back L2 -> L3.
// HWC row bands are contiguous byte ranges, so a band of an L2 tensor is
// the tensor's offset plus whole rows.
#pragma once

#include <cstdint>
#include <vector>

#include "wren/ir/ir.h"

namespace wren::backend {

struct BandRows {
  int out_begin = 0, out_rows = 0;  // output rows of the band
  int in_begin = 0, in_rows = 0;    // input rows it reads (halo included, clipped)
  int pad_top = 0, pad_bottom = 0;  // padding rows left at the real borders
};

// Ops a band can split: convolutions (dense, depthwise, grouped, dilated),
// pooling and add. Linear layers and the fused conv + max pool are not.
bool bandable(const ir::Op& op);

// The bands of `rows_per_band` output rows (the last one shorter) of `op`.
std::vector<BandRows> layer_bands(const ir::Graph& graph, const ir::Op& op, int rows_per_band);

// `op`'s params restricted to one band (its rows and border pads).
ir::OpParams band_params(const ir::Graph& graph, const ir::Op& op, const BandRows& band);

// Bytes of `rows` rows of a tensor.
uint64_t tensor_row_bytes(const ir::Tensor& tensor);

// The most input rows any band of `rows_per_band` output rows reads.
int max_band_input_rows(const ir::Graph& graph, const ir::Op& op, int rows_per_band);

}  // namespace wren::backend
