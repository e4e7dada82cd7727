// Max and average pooling on HWC activations. Window positions outside the
// input (padding) are ignored by max pooling; average pooling sums the
// window's elements inside the input and requantizes the sum with a
// per-tensor RequantView (the divisor lives in its multiplier and shift, so
// windows cut by padding count as full windows, ONNX count_include_pad = 1).
#pragma once

#include <string>

#include "wren/kernels/requant.h"
#include "wren/kernels/types.h"

namespace wren::kernels {

struct Pool2dParams {
  int in_h = 0, in_w = 0, c = 0;
  int out_h = 0, out_w = 0;
  int k_h = 2, k_w = 2;
  int stride_h = 2, stride_w = 2;
  int pad_top = 0, pad_left = 0, pad_bottom = 0, pad_right = 0;
  DType in_type = DType::u8;   // u8 or i8
  DType out_type = DType::u8;  // max pool: equal to in_type

  // Pooling multiplies nothing: 0, as every MAC count of wren reports it.
  long long macs() const { return 0; }
};

std::string validate_pool2d(const Pool2dParams& p);
// validate_pool2d() plus max pooling's own rule: out_type == in_type.
std::string validate_maxpool(const Pool2dParams& p);

void maxpool_ref(const Pool2dParams& p, const void* in, void* out);
// Split over output rows; AVX2 (32 channels per vector) when ctx's SIMD
// level allows, the same bits at every level.
void maxpool_ho(const KernelCtx& ctx, const Pool2dParams& p, const void* in, void* out);

void avgpool_ref(const Pool2dParams& p, const RequantView& rq, const void* in, void* out);
void avgpool_ho(const KernelCtx& ctx, const Pool2dParams& p, const RequantView& rq, const void* in,
                void* out);

}  // namespace wren::kernels
