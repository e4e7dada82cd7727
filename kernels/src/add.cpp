// Residual addition (add.h): the reference and the pixel-split variant, the
// latter in int32 (portable or AVX2) when an interval bound proves it exact,
// else in int64 (portable or AVX-512).
#include "wren/kernels/add.h"

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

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

// The greedy split of add.h: copy j takes what is left, clamped.
void store_copies(DType t, void* p, std::size_t i, int k, int64_t v, int32_t lo, int32_t hi);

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

void store_copies(DType t, void* p, std::size_t i, int k, int64_t v, int32_t lo, int32_t hi) {
  for (int j = 0; j < k; ++j) {
    const int64_t y = v < lo ? lo : (v > hi ? hi : v);
    store(t, p, i * static_cast<std::size_t>(k) + static_cast<std::size_t>(j), y, lo, hi);
    v -= y;
  }
}

struct Interval {
  __int128 lo, hi;
};

// floor(v / 2^s) is monotonic, and so is x * mul + add in x: the extremes
// of a stage's result are the images of the extremes of its input.
Interval stage_interval(const AddRequant& rq, Interval x) {
  if (!rq.enabled) return x;
  const __int128 a = x.lo * rq.mul + rq.add, b = x.hi * rq.mul + rq.add;
  return {std::min(a, b), std::max(a, b)};
}

Interval shifted(const AddRequant& rq, Interval v) {
  return rq.enabled ? Interval{v.lo >> rq.shift, v.hi >> rq.shift} : v;
}

bool in_int32(Interval v) {
  return v.lo >= INT32_MIN && v.hi <= INT32_MAX;
}

Interval type_interval(DType t) {
  return {dtype_min(t), dtype_max(t)};
}

// One stage in int32: disabled stages become {1, 0, 0} (the identity), a
// shift >= 31 of an int32 value equals a shift by 31.
struct Stage32 {
  uint32_t mul = 1, add = 0;
  int shift = 0;

  explicit Stage32(const AddRequant& rq)
      : mul(rq.enabled ? static_cast<uint32_t>(rq.mul) : 1u),
        add(rq.enabled ? static_cast<uint32_t>(rq.add) : 0u),
        shift(rq.enabled ? std::min(rq.shift, 31) : 0) {}

  int32_t operator()(int32_t x) const {
    return static_cast<int32_t>(static_cast<uint32_t>(x) * mul + add) >> shift;
  }
};

template <class TO>
struct OutBounds {
  int32_t lo, hi;
  // Clamping to [lo, hi] then saturating to the type equals clamping to the
  // saturated bounds (saturation is monotonic).
  explicit OutBounds(const AddParams& p) {
    constexpr int32_t kTypeLo = std::is_signed_v<TO> ? -128 : 0;
    constexpr int32_t kTypeHi = std::is_signed_v<TO> ? 127 : 255;
    lo = std::clamp(p.lo, kTypeLo, kTypeHi);
    hi = std::clamp(p.hi, kTypeLo, kTypeHi);
  }
};

// Elements [begin, end) in int64, the reference's arithmetic with the types
// fixed at compile time.
template <class T1, class T2, class TO>
void add_elements_int64(const AddParams& p, const T1* in1, const T2* in2, TO* out,
                        std::size_t begin, std::size_t end) {
  const OutBounds<TO> b(p);
  for (std::size_t i = begin; i < end; ++i) {
    const int64_t s =
        add_stage(p.out, (add_stage(p.in1, in1[i]) + add_stage(p.in2, in2[i])) >> p.sum_shift);
    out[i] = static_cast<TO>(s < b.lo ? b.lo : (s > b.hi ? b.hi : s));
  }
}

// The same in int32 (add_fits_int32(p) holds).
template <class T1, class T2, class TO>
void add_elements_int32(const AddParams& p, const T1* in1, const T2* in2, TO* out,
                        std::size_t begin, std::size_t end) {
  const OutBounds<TO> b(p);
  const Stage32 s1(p.in1), s2(p.in2), so(p.out);
  const int sum_shift = std::min(p.sum_shift, 31);
  for (std::size_t i = begin; i < end; ++i) {
    const int32_t s = so(static_cast<int32_t>(static_cast<uint32_t>(s1(in1[i])) +
                                              static_cast<uint32_t>(s2(in2[i]))) >>
                         sum_shift);
    out[i] = static_cast<TO>(std::clamp(s, b.lo, b.hi));
  }
}

template <class T>
__attribute__((target("avx2"))) inline __m256i load8_epi32(const T* p) {
  const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
  return std::is_signed_v<T> ? _mm256_cvtepi8_epi32(v) : _mm256_cvtepu8_epi32(v);
}

__attribute__((target("avx2"))) inline __m256i stage_avx2(__m256i x, __m256i mul, __m256i add,
                                                          __m128i shift) {
  return _mm256_sra_epi32(_mm256_add_epi32(_mm256_mullo_epi32(x, mul), add), shift);
}

// The formula's s before the clamp, in int32, 8 elements at a time (the
// stages of Stage32 as vectors).
struct Sum8 {
  __m256i m1, a1, m2, a2, mo, ao;
  __m128i c1, c2, co, cs;

  __attribute__((target("avx2"))) explicit Sum8(const AddParams& p) {
    const Stage32 s1(p.in1), s2(p.in2), so(p.out);
    m1 = _mm256_set1_epi32(static_cast<int32_t>(s1.mul));
    a1 = _mm256_set1_epi32(static_cast<int32_t>(s1.add));
    c1 = _mm_cvtsi32_si128(s1.shift);
    m2 = _mm256_set1_epi32(static_cast<int32_t>(s2.mul));
    a2 = _mm256_set1_epi32(static_cast<int32_t>(s2.add));
    c2 = _mm_cvtsi32_si128(s2.shift);
    mo = _mm256_set1_epi32(static_cast<int32_t>(so.mul));
    ao = _mm256_set1_epi32(static_cast<int32_t>(so.add));
    co = _mm_cvtsi32_si128(so.shift);
    cs = _mm_cvtsi32_si128(std::min(p.sum_shift, 31));
  }

  template <class T1, class T2>
  __attribute__((target("avx2"))) __m256i operator()(const T1* in1, const T2* in2) const {
    const __m256i r1 = stage_avx2(load8_epi32(in1), m1, a1, c1);
    const __m256i r2 = stage_avx2(load8_epi32(in2), m2, a2, c2);
    return stage_avx2(_mm256_sra_epi32(_mm256_add_epi32(r1, r2), cs), mo, ao, co);
  }
};

// 16 int32 as bytes of TO, saturating (exact for values in its range).
template <class TO>
__attribute__((target("avx2"))) inline __m128i pack16(__m256i y0, __m256i y1) {
  const __m256i w = _mm256_permute4x64_epi64(_mm256_packs_epi32(y0, y1), 0xD8);
  const __m128i l = _mm256_castsi256_si128(w), u = _mm256_extracti128_si256(w, 1);
  return std::is_signed_v<TO> ? _mm_packs_epi16(l, u) : _mm_packus_epi16(l, u);
}

// int32 path, 16 elements per step; the tail as add_elements_int32.
template <class T1, class T2, class TO>
__attribute__((target("avx2"))) void add_elements_avx2(const AddParams& p, const T1* in1,
                                                       const T2* in2, TO* out, std::size_t begin,
                                                       std::size_t end) {
  const OutBounds<TO> b(p);
  const Sum8 sum(p);
  const __m256i lo = _mm256_set1_epi32(b.lo), hi = _mm256_set1_epi32(b.hi);
  std::size_t i = begin;
  for (; i + 16 <= end; i += 16) {
    __m256i y[2];
    for (int h = 0; h < 2; ++h)
      y[h] = _mm256_min_epi32(_mm256_max_epi32(sum(in1 + i + 8 * h, in2 + i + 8 * h), lo), hi);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), pack16<TO>(y[0], y[1]));
  }
  add_elements_int32(p, in1, in2, out, i, end);
}

// out_copies = k > 1 in int32 (add_fits_int32 and copies_fit_int32 hold):
// s as add_elements_avx2 computes it, then k times y = clamp(v, lo, hi),
// v -= y with the unsaturated y (store_copies), each y stored saturated to
// the type by the packs (the saturation to int16 and then to 8 bits is the
// saturation to 8 bits). Element i's copies go to out[i * k, i * k + k).
template <class T1, class T2, class TO>
__attribute__((target("avx2"))) void add_copies_avx2(const AddParams& p, const T1* in1,
                                                     const T2* in2, TO* out, std::size_t begin,
                                                     std::size_t end) {
  const Stage32 s1(p.in1), s2(p.in2), so(p.out);
  const Sum8 sum(p);
  const __m256i lo = _mm256_set1_epi32(p.lo), hi = _mm256_set1_epi32(p.hi);
  const int k = p.out_copies;
  const auto uk = static_cast<std::size_t>(k);
  std::size_t i = begin;
  for (; i + 16 <= end; i += 16) {
    __m256i v[2] = {sum(in1 + i, in2 + i), sum(in1 + i + 8, in2 + i + 8)};
    alignas(16) uint8_t copy[kMaxAddCopies][16];
    __m128i bytes[kMaxAddCopies];
    for (int j = 0; j < k; ++j) {
      __m256i y[2];
      for (int h = 0; h < 2; ++h) {
        y[h] = _mm256_min_epi32(_mm256_max_epi32(v[h], lo), hi);
        v[h] = _mm256_sub_epi32(v[h], y[h]);
      }
      bytes[j] = pack16<TO>(y[0], y[1]);
    }
    TO* dst = out + i * uk;
    if (k == 2) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), _mm_unpacklo_epi8(bytes[0], bytes[1]));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 16), _mm_unpackhi_epi8(bytes[0], bytes[1]));
      continue;
    }
    for (int j = 0; j < k; ++j) _mm_store_si128(reinterpret_cast<__m128i*>(copy[j]), bytes[j]);
    for (std::size_t e = 0; e < 16; ++e) {
      for (std::size_t j = 0; j < uk; ++j) std::memcpy(dst + e * uk + j, &copy[j][e], 1);
    }
  }
  for (; i < end; ++i) {
    const int32_t s = so(static_cast<int32_t>(static_cast<uint32_t>(s1(in1[i])) +
                                              static_cast<uint32_t>(s2(in2[i]))) >>
                         std::min(p.sum_shift, 31));
    store_copies(p.out_type, out, i, k, s, p.lo, p.hi);
  }
}

// Whether every residual v of the copies (add.h: v_0 = s, v_(j+1) = v_j -
// clamp(v_j, lo, hi)) lies in int32 for all inputs: v_j - clamp(v_j) is
// v_j - lo below lo, v_j - hi above hi, else 0.
bool copies_fit_int32(const AddParams& p) {
  const AddRange s = add_sum_range(p);
  Interval v{s.lo, s.hi};
  for (int j = 0; j < p.out_copies; ++j) {
    if (!in_int32(v)) return false;
    v = {std::min<__int128>(0, v.lo - p.lo), std::max<__int128>(0, v.hi - p.hi)};
  }
  return true;
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC bug 105593 in the intrinsics
#endif

#define WREN_TARGET_AVX512 "avx512f,avx512bw,avx512dq,avx512vl"

template <class T>
__attribute__((target(WREN_TARGET_AVX512))) inline __m512i load8_epi64(const T* p) {
  const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
  return std::is_signed_v<T> ? _mm512_cvtepi8_epi64(v) : _mm512_cvtepu8_epi64(v);
}

// A disabled stage is the identity {1, 0, 0}; vpmullq keeps the low 64 bits
// of the product, exact because validate_add bounds every stage in int64.
struct Stage64 {
  __m512i mul, add;
  __m128i shift;
};

__attribute__((target(WREN_TARGET_AVX512))) inline Stage64 stage64(const AddRequant& rq) {
  return {_mm512_set1_epi64(rq.enabled ? rq.mul : 1), _mm512_set1_epi64(rq.enabled ? rq.add : 0),
          _mm_cvtsi32_si128(rq.enabled ? rq.shift : 0)};
}

__attribute__((target(WREN_TARGET_AVX512))) inline __m512i apply64(const Stage64& st, __m512i x) {
  return _mm512_sra_epi64(_mm512_add_epi64(_mm512_mullo_epi64(x, st.mul), st.add), st.shift);
}

// int64 path (the formula's own width), 8 elements per step; the tail as
// add_elements_int64.
template <class T1, class T2, class TO>
__attribute__((target(WREN_TARGET_AVX512))) void add_elements_avx512_int64(
    const AddParams& p, const T1* in1, const T2* in2, TO* out, std::size_t begin, std::size_t end) {
  const OutBounds<TO> b(p);
  const Stage64 s1 = stage64(p.in1), s2 = stage64(p.in2), so = stage64(p.out);
  const __m128i cs = _mm_cvtsi32_si128(p.sum_shift);
  const __m512i lo = _mm512_set1_epi64(b.lo), hi = _mm512_set1_epi64(b.hi);
  std::size_t i = begin;
  for (; i + 8 <= end; i += 8) {
    const __m512i s = _mm512_sra_epi64(
        _mm512_add_epi64(apply64(s1, load8_epi64(in1 + i)), apply64(s2, load8_epi64(in2 + i))), cs);
    const __m512i y = _mm512_min_epi64(_mm512_max_epi64(apply64(so, s), lo), hi);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm512_cvtepi64_epi8(y));
  }
  add_elements_int64(p, in1, in2, out, i, end);
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

template <class T>
const T* as(const void* p) {
  return static_cast<const T*>(p);
}

}  // namespace

bool add_fits_int32(const AddParams& p) {
  const Interval v1 = stage_interval(p.in1, type_interval(p.in1_type));
  const Interval v2 = stage_interval(p.in2, type_interval(p.in2_type));
  if (!in_int32(v1) || !in_int32(v2)) return false;
  const Interval r1 = shifted(p.in1, v1), r2 = shifted(p.in2, v2);
  const Interval sum{r1.lo + r2.lo, r1.hi + r2.hi};
  if (!in_int32(sum)) return false;
  const Interval s{sum.lo >> p.sum_shift, sum.hi >> p.sum_shift};
  return in_int32(stage_interval(p.out, s));
}

AddRange add_sum_range(const AddParams& p) {
  const Interval v1 = shifted(p.in1, stage_interval(p.in1, type_interval(p.in1_type)));
  const Interval v2 = shifted(p.in2, stage_interval(p.in2, type_interval(p.in2_type)));
  const Interval sum{(v1.lo + v2.lo) >> p.sum_shift, (v1.hi + v2.hi) >> p.sum_shift};
  const Interval s = shifted(p.out, stage_interval(p.out, sum));
  return {static_cast<int64_t>(s.lo), static_cast<int64_t>(s.hi)};
}

void add_ref(const AddParams& p, const void* in1, const void* in2, void* out) {
  const std::size_t n = static_cast<std::size_t>(p.pixels) * p.c;
  for (std::size_t i = 0; i < n; ++i) {
    const int64_t r1 = add_stage(p.in1, load(p.in1_type, in1, i));
    const int64_t r2 = add_stage(p.in2, load(p.in2_type, in2, i));
    store_copies(p.out_type, out, i, p.out_copies, add_stage(p.out, (r1 + r2) >> p.sum_shift), p.lo,
                 p.hi);
  }
}

void add_howo(const KernelCtx& ctx, const AddParams& p, const void* in1, const void* in2,
              void* out) {
  const Range px = split_range(p.pixels, ctx.core_id, ctx.num_cores);
  const std::size_t begin = static_cast<std::size_t>(px.begin) * p.c;
  const std::size_t end = static_cast<std::size_t>(px.end) * p.c;
  if (begin >= end) return;
  if (p.out_copies != 1 && effective_isa(ctx) >= Isa::avx2 && add_fits_int32(p) &&
      copies_fit_int32(p)) {
    auto run = [&]<class T1, class T2>(const T1* a, const T2* b) {
      if (p.out_type == DType::i8) {
        add_copies_avx2(p, a, b, static_cast<int8_t*>(out), begin, end);
      } else {
        add_copies_avx2(p, a, b, static_cast<uint8_t*>(out), begin, end);
      }
    };
    detail::with_input_type(p.in1_type, [&]<class T1>() {
      detail::with_input_type(p.in2_type, [&]<class T2>() { run(as<T1>(in1), as<T2>(in2)); });
    });
    return;
  }
  if (p.out_copies != 1) {
    // Wide sums: the reference's arithmetic on this core's pixels (8-bit
    // elements: one byte each).
    AddParams part = p;
    part.pixels = px.end - px.begin;
    add_ref(part, static_cast<const std::byte*>(in1) + begin,
            static_cast<const std::byte*>(in2) + begin,
            static_cast<std::byte*>(out) + begin * static_cast<std::size_t>(p.out_copies));
    return;
  }
  const bool int32 = add_fits_int32(p);
  const Isa isa = effective_isa(ctx);
  auto run = [&]<class T1, class T2, class TO>(const T1* a, const T2* b, TO* o) {
    if (int32 && isa >= Isa::avx2) {
      add_elements_avx2(p, a, b, o, begin, end);
    } else if (int32) {
      add_elements_int32(p, a, b, o, begin, end);
    } else if (isa >= Isa::avx512_vnni) {
      add_elements_avx512_int64(p, a, b, o, begin, end);
    } else {
      add_elements_int64(p, a, b, o, begin, end);
    }
  };
  auto with_out = [&]<class T1, class T2>(const T1* a, const T2* b) {
    if (p.out_type == DType::i8) {
      run(a, b, static_cast<int8_t*>(out));
    } else {
      run(a, b, static_cast<uint8_t*>(out));
    }
  };
  detail::with_input_type(p.in1_type, [&]<class T1>() {
    detail::with_input_type(p.in2_type, [&]<class T2>() { with_out(as<T1>(in1), as<T2>(in2)); });
  });
}

}  // namespace wren::kernels
