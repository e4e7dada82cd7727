// Host-optimised dense convolution for the runtime's `fast` mode: the same
// bits as conv2d_ref, computed with AVX-512 VNNI (vpdpbusd), AVX2 or portable
// code, chosen at run time from what the CPU supports.
//
//   PackedConv2d packed = pack_conv2d(p, weights_ohwi, best_isa());   // once, at bind
//   std::vector<std::byte> scratch(cores * host_conv2d_scratch_bytes(packed));
//   team.fork([&](int core) { host_conv2d({core, cores, slice(core)}, packed, data); });
//
// Method: per core a block of 8 output pixels is unfolded (im2col) into
// unsigned bytes (two such buffers: the next block is unfolded before the
// current one is multiplied); weights are repacked as [out_c / 16][K / 4][16][4] so that
// one vpdpbusd multiplies 4 input bytes of a pixel with 4 weights of 16
// output channels; an 8 pixel x 32 channel block keeps 16 accumulators.
// vpdpbusd multiplies unsigned by signed bytes: int8 inputs are stored as
// x + 128 (padding as 128, the offset image of zero) and the exact
// correction -128 * sum(w[o]) is added per output channel. All sums are
// exact in int32 (validate_conv2d bounds the window), so every ISA gives the
// reference's bits; requantization is kernels::requantize, then the
// saturating store of conv2d_ref.
//
// Without VNNI (Isa::avx2) the weights are packed as int16 pairs
// [out_c / 16][K / 2][16][2] and the pixels are unfolded straight into int16
// (6-pixel blocks, i8 sign-extended, no offset): vpmaddwd adds two exact
// products into int32, the same sums as vpdpbusd; requantization is fused on
// the accumulators (conv2d_host_avx2.cpp). Layers with short kernel rows
// (in_c * k_w <= 16, e.g. a first layer of one channel) skip the columns:
// each output row's k_h input rows are widened once and read in place
// (the row layout, PackedConv2d::row_taps).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "wren/kernels/conv2d.h"
#include "wren/kernels/isa.h"

namespace wren::kernels::host {

// The SIMD levels (isa.h), under the names the host API has always used.
using kernels::best_isa;
using kernels::Isa;
using kernels::isa_name;
using kernels::isa_supported;

// Dense convolutions (groups == 1) of any kernel, stride and padding.
bool host_conv2d_supports(const Conv2dParams& p);

struct PackedConv2d {
  Conv2dParams params;
  Isa isa = Isa::portable;
  int k = 0;       // window length k_h * k_w * in_c
  int k4 = 0;      // k rounded up to a multiple of 4
  int oc_pad = 0;  // out_c rounded up to a multiple of 16
  // Portable and VNNI: [oc_pad / 16][k4 / 4][16][4], zero padded; the sums
  // per output channel; -128 * the sums (mod 2^32), for int8 inputs.
  std::vector<int8_t> weights;
  std::vector<int32_t> weight_sums;
  std::vector<int32_t> offset_correction;
  // Isa::avx2 only: [oc_pad / 16][taps / 2][16][2] with taps = k4 (column
  // layout), or 2 * row_pairs * in_c * k_w + (k_h - 2 * row_pairs) * row_taps
  // (row layout: each unpaired kernel row's in_c * k_w taps padded with zero
  // weights to row_taps, even).
  std::vector<int16_t> weights16;
  int row_taps = 0;  // Isa::avx2: > 0 for the row layout (short kernel rows)
  // Isa::avx2 row layout with an odd in_c * k_w (a 5x5 one-channel first
  // layer): kernel rows 2j and 2j + 1 (j < row_pairs = k_h / 2) pair tap t of
  // one with tap t of the other (no zero tap per row: 13 steps instead of 15
  // for 5x5), packed first; the rest as above.
  int row_pairs = 0;
  // Isa::avx2: input channels summed into one before the products. When
  // every weight repeats over groups of in_copies consecutive input
  // channels (the consumers of an add's out_copies), w * x_0 + ... + w *
  // x_(k-1) = w * (x_0 + ... + x_(k-1)): the unfold sums each group into one
  // int16 (|sum| <= 8 * 255) and the weights keep one tap per group, so k,
  // k4 and weights16 count in_c / in_copies channels per tap.
  int in_copies = 1;
  // Isa::avx2: per output channel, the largest |window sum| (sum of |w| times
  // the largest input magnitude): where it times |mul| plus |add| fits
  // int32, the epilogue requantizes in 32 bits.
  std::vector<int32_t> acc_bound;
  // Isa::avx2: the epilogue's requant table for `requant` (prepare_requant),
  // else built per call in the scratch.
  std::vector<std::byte> requant_table;
  RequantView requant{};
  bool requant_acc_in = false;
};

// Throws Error(internal) when `p` is not supported or `isa` is not available.
PackedConv2d pack_conv2d(const Conv2dParams& p, const int8_t* weights_ohwi, Isa isa);

// Builds, once, what every call whose d.rq is `rq` (the same arrays, shift
// and bounds) and whose d.acc_in is set iff `acc_in` would build per call
// (Isa::avx2: its requant table); other calls still work. Requires an 8-bit
// output type; no-op for the other ISAs.
void prepare_requant(PackedConv2d& packed, const RequantView& rq, bool acc_in);

// Scratch bytes one core needs (a multiple of 64).
std::size_t host_conv2d_scratch_bytes(const PackedConv2d& packed);

// Computes the output rows split_range(out_h, core, cores) gives this core
// (Isa::avx2: output pixels, split in whole 6-pixel blocks).
// d.weights is ignored (the packed copy is used); d.acc_in is honoured.
void host_conv2d(const KernelCtx& ctx, const PackedConv2d& packed, const Conv2dData& d);

}  // namespace wren::kernels::host
