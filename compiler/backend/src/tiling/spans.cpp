#include "spans.h"

#include <algorithm>

namespace wren::backend::tiling {

std::vector<Span> split_even(int n, int t) {
  std::vector<Span> out;
  for (int b = 0; b < n; b += t) out.push_back({b, std::min(t, n - b)});
  return out;
}

Extent window_extent(Span out, const Window& w, int in_size) {
  const int start = out.begin * w.stride - w.pad_lo;
  const int end = (out.begin + out.size - 1) * w.stride - w.pad_lo + w.span();
  const int a = std::max(0, start);
  const int b = std::min(in_size, end);
  return {a, b - a, a - start, end - b};
}

Extent identity_extent(Span out) {
  return {out.begin, out.size, 0, 0};
}

}  // namespace wren::backend::tiling
