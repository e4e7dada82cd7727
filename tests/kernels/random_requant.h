// Random requantization parameters covering the corners of requant.h's
// contract: shift 0, large shifts, negative multipliers, saturation at both
// bounds, clamp ranges narrower and wider than the storage type.
#pragma once

#include <random>
#include <string>

#include "core_runner.h"
#include "wren/kernels/requant.h"
#include "wren/kernels/types.h"

namespace wren::kernels::testing {

inline Requant random_requant(std::mt19937& rng, int channels, DType out_type) {
  constexpr int64_t kMulMax = (int64_t{1} << 31) - 1;
  constexpr int64_t kAddMax = (int64_t{1} << 61) - 1;
  Requant rq;
  const int n = chance(rng, 0.7) ? channels : 1;
  const int style = uniform(rng, 0, 4);
  switch (style) {
    case 0: rq.shift = uniform(rng, 8, 24); break;   // typical fixed point
    case 1: rq.shift = 0; break;                     // plain integer scale
    case 2: rq.shift = uniform(rng, 40, 62); break;  // large shift, large multipliers
    case 3: rq.shift = uniform(rng, 0, 8); break;    // huge gain: saturates both ways
    default: rq.shift = uniform(rng, 1, 62); break;  // anything in range
  }
  for (int i = 0; i < n; ++i) {
    int64_t mul = 0, add = 0;
    switch (style) {
      case 0:
        mul = uniform64(rng, 1, int64_t{1} << (rq.shift - 6));
        add = uniform64(rng, -(int64_t{1} << (rq.shift + 6)), int64_t{1} << (rq.shift + 6));
        break;
      case 1:
        mul = uniform64(rng, 0, 3);
        add = uniform64(rng, -300, 300);
        break;
      case 2:
        mul = uniform64(rng, kMulMax / 2, kMulMax);
        add = uniform64(rng, -kAddMax, kAddMax);
        break;
      case 3:
        mul = chance(rng, 0.5) ? kMulMax : uniform64(rng, 1000, kMulMax);
        add = uniform64(rng, -1000, 1000);
        break;
      default:
        mul = uniform64(rng, 0, kMulMax);
        add = uniform64(rng, -kAddMax, kAddMax);
        break;
    }
    if (chance(rng, 0.25)) mul = -mul;
    rq.mul.push_back(mul);
    rq.add.push_back(add);
  }
  const int32_t tmin = out_type == DType::i8 ? -128 : 0;
  const int32_t tmax = out_type == DType::i8 ? 127 : 255;
  const int clamp_style = uniform(rng, 0, 3);
  if (clamp_style == 0) {  // a narrower range inside the type
    rq.lo = uniform(rng, tmin, tmax);
    rq.hi = uniform(rng, rq.lo, tmax);
  } else if (clamp_style == 1) {  // wider than the type: the store saturates
    rq.lo = tmin - uniform(rng, 0, 1000);
    rq.hi = tmax + uniform(rng, 0, 1000);
  } else {
    rq.lo = tmin;
    rq.hi = tmax;
  }
  return rq;
}

inline std::string describe(const Requant& rq) {
  std::string s = "requant{shift=" + std::to_string(rq.shift) + " lo=" + std::to_string(rq.lo) +
                  " hi=" + std::to_string(rq.hi) + " mul[0]=" + std::to_string(rq.mul[0]) +
                  " add[0]=" + std::to_string(rq.add[0]) +
                  " channels=" + std::to_string(rq.mul.size()) + "}";
  return s;
}

}  // namespace wren::kernels::testing
