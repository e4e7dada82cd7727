// The PULP-NN work split: each of `cores` cores takes a contiguous chunk of
// ceil(n / cores) items; the last cores may get fewer or none.
#pragma once

namespace wren::kernels {

struct Range {
  int begin = 0;
  int end = 0;
  int size() const { return end - begin; }
  bool empty() const { return end <= begin; }
};

// chunk = ceil(n / cores); begin = min(chunk * core, n); end = min(begin + chunk, n).
constexpr Range split_range(int n, int core, int cores) {
  const int chunk = cores > 0 ? (n + cores - 1) / cores : n;
  const int begin = chunk * core < n ? chunk * core : n;
  const int end = begin + chunk < n ? begin + chunk : n;
  return Range{begin, end};
}

}  // namespace wren::kernels
