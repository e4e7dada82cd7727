// Fully connected layer: out[o] = sum_i in[i] * w[o][i] + bias[o], int32
// accumulation; the output is either that int32 value (the network's raw
// outputs) or its requantization to 8 bits.
#pragma once

#include <string>

#include "wren/kernels/requant.h"
#include "wren/kernels/types.h"

namespace wren::kernels {

struct LinearParams {
  int in_features = 0;
  int out_features = 0;
  DType in_type = DType::u8;    // u8 or i8
  DType out_type = DType::i32;  // i32 (raw), or u8 / i8 (requantized)

  long long macs() const { return static_cast<long long>(in_features) * out_features; }
};

struct LinearData {
  const void* in = nullptr;         // [in_features]
  const int8_t* weights = nullptr;  // [out_features][in_features]
  const int32_t* bias = nullptr;    // optional [out_features]
  RequantView rq{};                 // used when out_type is 8-bit
  void* out = nullptr;              // [out_features]
};

std::string validate_linear(const LinearParams& p);

void linear_ref(const LinearParams& p, const LinearData& d);
// Split over output features.
void linear_co(const KernelCtx& ctx, const LinearParams& p, const LinearData& d);

}  // namespace wren::kernels
