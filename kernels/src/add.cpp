// Residual addition (add.h): the reference and the pixel-split variant.
#include "wren/kernels/add.h"

#include <cstddef>
#include <cstdint>

#include "kernel_common.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels {
namespace {

constexpr int64_t add_stage(const AddRequant& rq, int64_t x) {
  return rq.enabled ? (x * rq.mul + rq.add) >> rq.shift : x;
}

int64_t load(DType t, const void* p, std::size_t i) {
  return t == DType::i8 ? static_cast<const int8_t*>(p)[i] : static_cast<const uint8_t*>(p)[i];
}

void store(DType t, void* p, std::size_t i, int64_t v, int32_t lo, int32_t hi) {
  const int64_t clamped = v < lo ? lo : (v > hi ? hi : v);
  if (t == DType::i8) {
    static_cast<int8_t*>(p)[i] =
        static_cast<int8_t>(detail::saturate(static_cast<int32_t>(clamped), -128, 127));
  } else {
    static_cast<uint8_t*>(p)[i] =
        static_cast<uint8_t>(detail::saturate(static_cast<int32_t>(clamped), 0, 255));
  }
}

// Elements [begin, end): the same arithmetic as the reference, with the
// input and output types fixed at compile time so the loop vectorises.
template <class T1, class T2, class TO>
void add_elements(const AddParams& p, const T1* in1, const T2* in2, TO* out, std::size_t begin,
                  std::size_t end) {
  constexpr int64_t kTypeLo = sizeof(TO) == 1 && static_cast<TO>(-1) < 0 ? -128 : 0;
  constexpr int64_t kTypeHi = kTypeLo == 0 ? 255 : 127;
  // Clamping to [lo, hi] then saturating to the type equals clamping to the
  // saturated bounds (saturation is monotonic).
  const int64_t lo = p.lo < kTypeLo ? kTypeLo : (p.lo > kTypeHi ? kTypeHi : p.lo);
  const int64_t hi = p.hi < kTypeLo ? kTypeLo : (p.hi > kTypeHi ? kTypeHi : p.hi);
  for (std::size_t i = begin; i < end; ++i) {
    const int64_t s = add_stage(p.out, add_stage(p.in1, in1[i]) + add_stage(p.in2, in2[i]));
    out[i] = static_cast<TO>(s < lo ? lo : (s > hi ? hi : s));
  }
}

template <class T>
const T* as(const void* p) {
  return static_cast<const T*>(p);
}

}  // namespace

void add_ref(const AddParams& p, const void* in1, const void* in2, void* out) {
  const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
  for (std::size_t i = 0; i < n; ++i) {
    const int64_t r1 = add_stage(p.in1, load(p.in1_type, in1, i));
    const int64_t r2 = add_stage(p.in2, load(p.in2_type, in2, i));
    store(p.out_type, out, i, add_stage(p.out, r1 + r2), p.lo, p.hi);
  }
}

void add_howo(const KernelCtx& ctx, const AddParams& p, const void* in1, const void* in2,
              void* out) {
  const Range px = split_range(p.pixels, ctx.core_id, ctx.num_cores);
  const std::size_t begin = static_cast<std::size_t>(px.begin) * p.c;
  const std::size_t end = static_cast<std::size_t>(px.end) * p.c;
  auto with_out = [&]<class T1, class T2>(const T1* a, const T2* b) {
    if (p.out_type == DType::i8) {
      add_elements(p, a, b, static_cast<int8_t*>(out), begin, end);
    } else {
      add_elements(p, a, b, static_cast<uint8_t*>(out), begin, end);
    }
  };
  detail::with_input_type(p.in1_type, [&]<class T1>() {
    detail::with_input_type(p.in2_type, [&]<class T2>() { with_out(as<T1>(in1), as<T2>(in2)); });
  });
}

}  // namespace wren::kernels
