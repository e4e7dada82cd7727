// Element types and the per-core execution context shared by every kernel.
//
// Layouts: activations are HWC (channel fastest), dense, batch 1; convolution
// weights are O-H-W-I with I = input channels per group; fully connected
// weights are [out][in]. Buffers handed to a kernel are dense: the runtime
// places tiles in their own L1 buffers and moves strided data with the DMA.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "wren/kernels/isa.h"

namespace wren::kernels {

enum class DType : uint8_t { u8 = 0, i8 = 1, i32 = 2 };

constexpr int dtype_bytes(DType t) {
  return t == DType::i32 ? 4 : 1;
}
constexpr const char* dtype_name(DType t) {
  return t == DType::u8 ? "u8" : t == DType::i8 ? "i8" : "i32";
}
// Clamp bounds of an 8-bit storage type.
constexpr int32_t dtype_min(DType t) {
  return t == DType::u8 ? 0 : t == DType::i8 ? -128 : INT32_MIN;
}
constexpr int32_t dtype_max(DType t) {
  return t == DType::u8 ? 255 : t == DType::i8 ? 127 : INT32_MAX;
}

// What one cluster core sees when it runs its share of a kernel: its id, the
// team size, and its own slice of scratch memory (im2col buffers), sized by
// the kernel's *_scratch_bytes() query. `isa` is the SIMD level the kernel
// may use on the host (empty: best_isa(); a level the CPU lacks falls back to
// best_isa()); it changes speed only, never the bits or the memory touched.
struct KernelCtx {
  int core_id = 0;
  int num_cores = 1;
  std::span<std::byte> scratch{};
  std::optional<Isa> isa{};
};

// The level a kernel runs at for `ctx`.
inline Isa effective_isa(const KernelCtx& ctx) {
  const Isa best = best_isa();
  return ctx.isa && *ctx.isa < best ? *ctx.isa : best;
}

}  // namespace wren::kernels
