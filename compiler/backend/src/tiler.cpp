#include "wren/backend/tiler.h"

#include <algorithm>
#include <array>
#include <limits>
#include <set>

#include "wren/base/error.h"
#include "wren/kernels/conv2d_maxpool.h"
#include "wren/kernels/select.h"

namespace wren::backend {
namespace {

using kernels::DType;
using kernels::KernelId;

constexpr int kMaxTilesPerLayer = 4096;

uint64_t align_up(uint64_t v, uint64_t a) {
  return (v + a - 1) / a * a;
}

struct Span1 {
  int begin = 0, size = 0;
};

std::vector<Span1> split_even(int n, int t) {
  std::vector<Span1> out;
  for (int b = 0; b < n; b += t) out.push_back({b, std::min(t, n - b)});
  return out;
}

// Input rows (or columns) an output range reads, clipped to the tensor; the
// clipped part becomes the tile's own padding.
struct Extent {
  int begin = 0, size = 0, pad_lo = 0, pad_hi = 0;
};

Extent input_extent(Span1 out, int stride, int k, int pad_lo, int in_size) {
  const int start = out.begin * stride - pad_lo;
  const int end = (out.begin + out.size - 1) * stride - pad_lo + k;
  const int a = std::max(0, start);
  const int b = std::min(in_size, end);
  return {a, b - a, a - start, end - b};
}

// Drops unit dimensions and folds contiguous ones, so that a dense copy is 1-D.
Transfer make_transfer(MemLevel src_level, uint64_t src, MemLevel dst_level, uint64_t dst,
                       uint64_t inner, uint64_t c1, uint64_t ss1, uint64_t ds1, uint64_t c2,
                       uint64_t ss2, uint64_t ds2) {
  if (c1 > 1 && inner == ss1 && inner == ds1) {
    inner *= c1;
    c1 = 1;
  }
  if (c1 == 1) {
    c1 = c2;
    ss1 = ss2;
    ds1 = ds2;
    c2 = 1;
    if (c1 > 1 && inner == ss1 && inner == ds1) {
      inner *= c1;
      c1 = 1;
    }
  } else if (c2 > 1 && ss2 == c1 * ss1 && ds2 == c1 * ds1) {
    c1 *= c2;
    c2 = 1;
  }
  if (c1 == 1) ss1 = ds1 = 0;
  if (c2 == 1) ss2 = ds2 = 0;
  const auto u32 = [](uint64_t v) {
    WREN_ASSERT(v <= std::numeric_limits<uint32_t>::max());
    return static_cast<uint32_t>(v);
  };
  return Transfer{src_level, u32(src), dst_level, u32(dst), u32(inner), u32(c1),
                  u32(ss1),  u32(ds1), u32(c2),   u32(ss2), u32(ds2)};
}

// A dense [rows][cols][chs] region of an HWC tensor [h][w][c] at `base`.
struct Region {
  int row = 0, rows = 0, col = 0, cols = 0, ch = 0, chs = 0;
};

Transfer l2_to_l1(uint32_t base, int w, int c, int elem, const Region& r, uint32_t l1) {
  const uint64_t e = static_cast<uint64_t>(elem);
  const uint64_t src = base + ((static_cast<uint64_t>(r.row) * w + r.col) * c + r.ch) * e;
  return make_transfer(MemLevel::l2, src, MemLevel::l1, l1, r.chs * e, r.cols, c * e, r.chs * e,
                       r.rows, static_cast<uint64_t>(w) * c * e,
                       static_cast<uint64_t>(r.cols) * r.chs * e);
}

Transfer l1_to_l2(uint32_t l1, uint32_t base, int w, int c, int elem, const Region& r) {
  const uint64_t e = static_cast<uint64_t>(elem);
  const uint64_t dst = base + ((static_cast<uint64_t>(r.row) * w + r.col) * c + r.ch) * e;
  return make_transfer(MemLevel::l1, l1, MemLevel::l2, dst, r.chs * e, r.cols, r.chs * e, c * e,
                       r.rows, static_cast<uint64_t>(r.cols) * r.chs * e,
                       static_cast<uint64_t>(w) * c * e);
}

Transfer l2_to_l1_flat(uint64_t src, uint32_t l1, uint64_t bytes) {
  return make_transfer(MemLevel::l2, src, MemLevel::l1, l1, bytes, 1, 0, 0, 1, 0, 0);
}

std::vector<int> distinct_tile_sizes(int n, int multiple) {
  std::set<int> sizes;
  for (int parts = 1; parts <= n; ++parts) {
    int t = (n + parts - 1) / parts;
    if (multiple > 1 && t > multiple) t = static_cast<int>(align_up(t, multiple));
    sizes.insert(std::min(t, n));
  }
  return {sizes.rbegin(), sizes.rend()};
}

// Input-channel tile sizes: the whole, then halves, quarters, ... (multiples of 4).
std::vector<int> input_channel_tile_sizes(int n) {
  std::vector<int> sizes{n};
  for (int parts = 2; parts <= 64; parts *= 2) {
    const int t = static_cast<int>(align_up((n + parts - 1) / parts, 4));
    if (t < 4 || t >= sizes.back()) break;
    sizes.push_back(t);
  }
  return sizes;
}

struct Choice {
  int rows = 1, cols = 1, chs = 1, in_chs = 1;
  KernelId kernel = KernelId::count;
  bool double_buffer = true;
};

class LayerTiler {
 public:
  LayerTiler(const ir::Graph& g, int index, const Target& t, const LayerPlacement& pl)
      : graph_(g),
        op_(g.ops.at(static_cast<std::size_t>(index))),
        target_(t),
        placement_(pl),
        layout_(param_layout(op_)) {
    out_ = &g.tensor(op_.output);
    in_ = &g.tensor(op_.inputs.at(0));
    WREN_ASSERT(placement_.input_l2_offsets.size() == op_.inputs.size());
  }

  LayerTiling run();

 private:
  bool build(const Choice& c, bool keep, LayerTiling& out);
  std::vector<Choice> candidates();

  const ir::Graph& graph_;
  const ir::Op& op_;
  const Target& target_;
  const LayerPlacement& placement_;
  ParamLayout layout_;
  const ir::Tensor* out_ = nullptr;
  const ir::Tensor* in_ = nullptr;
  uint64_t min_bytes_needed_ = std::numeric_limits<uint64_t>::max();
};

std::vector<Choice> LayerTiler::candidates() {
  std::vector<Choice> out;
  const int cores = target_.cores;
  const auto rows_list = [&] { return distinct_tile_sizes(out_->shape.h, 1); };
  const auto cols_list = [&](bool split) {
    return split ? distinct_tile_sizes(out_->shape.w, 1) : std::vector<int>{out_->shape.w};
  };
  // Phases, cheapest first: double-buffered full-width tiles, then column
  // tiles (narrower tiles multiply halos and DMA rows), then the same with
  // single buffers (no transfer/compute overlap) when nothing else fits.
  for (const auto& [double_buffer, split_cols] :
       {std::pair{true, false}, std::pair{true, true}, std::pair{false, false},
        std::pair{false, true}}) {
    if (split_cols && op_.type == ir::OpType::linear) continue;
    switch (op_.type) {
      case ir::OpType::conv2d: {
        const auto& p = op_.conv();
        const bool dense = p.groups == 1;
        const bool depthwise = kernels::is_depthwise(p) && p.groups > 1;
        const std::vector<int> chs =
            dense || depthwise ? distinct_tile_sizes(p.out_c, 4) : std::vector<int>{p.out_c};
        const std::vector<int> ics =
            dense ? input_channel_tile_sizes(p.in_c) : std::vector<int>{p.in_c};
        for (KernelId k : kernels::conv2d_candidates(p, cores))
          for (int r : rows_list())
            for (int c : cols_list(split_cols))
              for (int oc : chs)
                for (int ic : ics) out.push_back({r, c, oc, depthwise ? oc : ic, k, double_buffer});
        break;
      }
      case ir::OpType::conv2d_maxpool: {
        // Output-channel tiles hold whole accumulators (all their copies).
        const auto& p = op_.conv_pool();
        for (int r : rows_list())
          for (int c : cols_list(split_cols))
            for (int oc : distinct_tile_sizes(p.conv.out_c, 4))
              out.push_back(
                  {r, c, oc * p.copies, p.conv.in_c, KernelId::conv2d_maxpool_co, double_buffer});
        break;
      }
      case ir::OpType::maxpool:
      case ir::OpType::avgpool: {
        const KernelId k =
            op_.type == ir::OpType::maxpool ? KernelId::maxpool_ho : KernelId::avgpool_ho;
        for (int r : rows_list())
          for (int c : cols_list(split_cols))
            for (int ch : distinct_tile_sizes(op_.pool().c, 4))
              out.push_back({r, c, ch, ch, k, double_buffer});
        break;
      }
      case ir::OpType::add:
        for (int r : rows_list())
          for (int c : cols_list(split_cols))
            for (int ch : distinct_tile_sizes(out_->shape.c, 4))
              out.push_back({r, c, ch, ch, KernelId::add_howo, double_buffer});
        break;
      case ir::OpType::linear:
        for (int oc : distinct_tile_sizes(op_.linear().out_features, 1))
          out.push_back({1, 1, oc, op_.linear().in_features, KernelId::linear_co, double_buffer});
        break;
    }
    bool any_fits = false;
    for (const Choice& c : out) {
      LayerTiling scratch;
      if (build(c, false, scratch)) {
        any_fits = true;
        break;
      }
    }
    if (any_fits) break;
    out.clear();
  }
  return out;
}

bool LayerTiler::build(const Choice& ch, bool keep, LayerTiling& result) {
  const uint32_t align = target_.l1_alignment_bytes;
  const int in_elem = kernels::dtype_bytes(in_->dtype);
  const int out_elem = kernels::dtype_bytes(out_->dtype);
  const bool is_conv = op_.type == ir::OpType::conv2d;
  const bool is_pool = op_.type == ir::OpType::maxpool || op_.type == ir::OpType::avgpool;
  const bool is_add = op_.type == ir::OpType::add;
  const bool is_linear = op_.type == ir::OpType::linear;
  const bool is_conv_pool = op_.type == ir::OpType::conv2d_maxpool;
  const int copies = is_conv_pool ? op_.conv_pool().copies : 1;

  // Geometry of each dimension.
  const std::vector<Span1> row_t = split_even(is_linear ? 1 : out_->shape.h, ch.rows);
  const std::vector<Span1> col_t = split_even(is_linear ? 1 : out_->shape.w, ch.cols);
  const int out_channels = is_linear ? op_.linear().out_features : out_->shape.c;
  const std::vector<Span1> oc_t = split_even(out_channels, ch.chs);
  bool dense_conv = false, depthwise = false;
  int k_h = 1, k_w = 1, s_h = 1, s_w = 1, p_t = 0, p_l = 0;
  if (is_conv) {
    const auto& p = op_.conv();
    dense_conv = p.groups == 1;
    depthwise = !dense_conv && kernels::is_depthwise(p);
    k_h = p.k_h, k_w = p.k_w, s_h = p.stride_h, s_w = p.stride_w, p_t = p.pad_top, p_l = p.pad_left;
  } else if (is_pool) {
    const auto& p = op_.pool();
    k_h = p.k_h, k_w = p.k_w, s_h = p.stride_h, s_w = p.stride_w, p_t = p.pad_top, p_l = p.pad_left;
  }
  const int in_channels = is_linear ? op_.linear().in_features : in_->shape.c;
  const std::vector<Span1> ic_t =
      dense_conv ? split_even(in_channels, ch.in_chs) : std::vector<Span1>{{0, in_channels}};
  const bool input_follows_oc = depthwise || is_pool || is_add;  // input channels = output channels
  const std::size_t n_tiles = oc_t.size() * row_t.size() * col_t.size() * ic_t.size();
  if (n_tiles > static_cast<std::size_t>(kMaxTilesPerLayer)) return false;

  std::vector<Extent> ey, ex;
  // conv2d_maxpool: the conv map rows / columns a tile's pooled outputs read
  // (their extents give the input's).
  std::vector<Extent> map_y, map_x;
  int max_in_rows = 1, max_in_cols = 1;
  if (is_conv_pool) {
    const auto& [cv, pl, k] = op_.conv_pool();
    const auto chain = [](Span1 out, int pool_s, int pool_k, int pool_pad, int map_size, int conv_s,
                          int conv_k, int conv_pad, int in_size, std::vector<Extent>& map,
                          std::vector<Extent>& in, int& max_in) {
      map.push_back(input_extent(out, pool_s, pool_k, pool_pad, map_size));
      if (map.back().size <= 0) return false;
      in.push_back(
          input_extent({map.back().begin, map.back().size}, conv_s, conv_k, conv_pad, in_size));
      if (in.back().size <= 0) return false;
      max_in = std::max(max_in, in.back().size);
      return true;
    };
    for (Span1 r : row_t) {
      if (!chain(r, pl.stride_h, pl.k_h, pl.pad_top, cv.out_h, cv.stride_h, cv.k_h, cv.pad_top,
                 cv.in_h, map_y, ey, max_in_rows))
        return false;
    }
    for (Span1 c : col_t) {
      if (!chain(c, pl.stride_w, pl.k_w, pl.pad_left, cv.out_w, cv.stride_w, cv.k_w, cv.pad_left,
                 cv.in_w, map_x, ex, max_in_cols))
        return false;
    }
  } else if (is_conv || is_pool) {
    for (Span1 r : row_t) {
      ey.push_back(input_extent(r, s_h, k_h, p_t, in_->shape.h));
      if (ey.back().size <= 0) return false;
      max_in_rows = std::max(max_in_rows, ey.back().size);
    }
    for (Span1 c : col_t) {
      ex.push_back(input_extent(c, s_w, k_w, p_l, in_->shape.w));
      if (ex.back().size <= 0) return false;
      max_in_cols = std::max(max_in_cols, ex.back().size);
    }
  } else if (is_add) {
    for (Span1 r : row_t) ey.push_back({r.begin, r.size, 0, 0});
    for (Span1 c : col_t) ex.push_back({c.begin, c.size, 0, 0});
    max_in_rows = ch.rows;
    max_in_cols = ch.cols;
  }
  const int max_oc = oc_t.front().size;
  const int max_ic = input_follows_oc ? max_oc : ic_t.front().size;
  const int k_area = k_h * k_w;

  // Buffer sizes.
  uint64_t in_bytes = 0, w_bytes = 0, out_bytes = 0, psum_bytes = 0, scratch_per_core = 0;
  const int rq_ch = layout_.requant_channels;
  const uint64_t rq_bytes = rq_ch == 0 ? 0 : 16ull * (rq_ch == 1 ? 1 : max_oc);
  const uint64_t bias_bytes = layout_.bias_bytes == 0 ? 0 : 4ull * max_oc;
  if (is_linear) {
    in_bytes = static_cast<uint64_t>(in_channels) * in_elem;
    w_bytes = static_cast<uint64_t>(max_oc) * in_channels;
    out_bytes = static_cast<uint64_t>(max_oc) * out_elem;
  } else {
    in_bytes = static_cast<uint64_t>(max_in_rows) * max_in_cols * max_ic * in_elem;
    out_bytes = static_cast<uint64_t>(ch.rows) * ch.cols * max_oc * out_elem;
    if (is_conv) {
      const auto& p = op_.conv();
      const int w_ic = dense_conv ? max_ic : p.in_c_per_group();
      w_bytes = static_cast<uint64_t>(max_oc) * k_area * w_ic;
      if (ic_t.size() > 1) psum_bytes = static_cast<uint64_t>(ch.rows) * ch.cols * max_oc * 4;
      if (ch.kernel == KernelId::conv2d_im2col_ho || ch.kernel == KernelId::conv2d_im2col_co) {
        kernels::Conv2dParams tp = p;
        tp.in_c = dense_conv ? max_ic : p.in_c;
        scratch_per_core = align_up(kernels::conv2d_im2col_scratch_bytes(tp), align);
      }
    } else if (is_conv_pool) {
      const auto& p = op_.conv_pool();
      w_bytes = static_cast<uint64_t>(max_oc / copies) * p.conv.k_h * p.conv.k_w * p.conv.in_c;
      scratch_per_core = align_up(kernels::conv2d_maxpool_scratch_bytes(p), align);
    }
  }

  // Loads per kind in tile order (oc, row, col, ic): decides one or two slots.
  const std::size_t n_spatial = row_t.size() * col_t.size();
  const std::size_t input_loads =
      input_follows_oc ? oc_t.size() * n_spatial : (n_spatial * ic_t.size() == 1 ? 1 : n_tiles);
  const std::size_t weight_loads = ic_t.size() == 1 ? oc_t.size() : n_tiles;
  const std::size_t rq_loads = oc_t.size();
  const std::size_t out_tiles = oc_t.size() * n_spatial;
  const auto slots = [&](std::size_t loads) { return ch.double_buffer && loads > 1 ? 2 : 1; };

  // L1 layout.
  uint64_t cursor = 0;
  const auto place = [&](uint64_t bytes, int count) {
    std::array<uint32_t, 2> at{0, 0};
    for (int s = 0; s < count; ++s) {
      at[s] = static_cast<uint32_t>(std::min<uint64_t>(cursor, UINT32_MAX));
      cursor = align_up(cursor + bytes, align);
    }
    if (count == 1) at[1] = at[0];
    return at;
  };
  const auto in_at = place(in_bytes, slots(input_loads));
  const auto in2_at = is_add ? place(in_bytes, slots(input_loads)) : std::array<uint32_t, 2>{0, 0};
  const auto w_at = w_bytes ? place(w_bytes, slots(weight_loads)) : std::array<uint32_t, 2>{0, 0};
  const auto rq_at = rq_bytes ? place(rq_bytes, slots(rq_loads)) : std::array<uint32_t, 2>{0, 0};
  const auto b_at = bias_bytes ? place(bias_bytes, slots(rq_loads)) : std::array<uint32_t, 2>{0, 0};
  const auto out_at = place(out_bytes, slots(out_tiles));
  const auto psum_at = psum_bytes ? place(psum_bytes, 1) : std::array<uint32_t, 2>{0, 0};
  const auto im2col_at =
      scratch_per_core ? place(scratch_per_core * target_.cores, 1) : std::array<uint32_t, 2>{0, 0};
  min_bytes_needed_ = std::min(min_bytes_needed_, cursor);
  if (cursor > target_.l1_budget_bytes) return false;

  // Tiles.
  result = LayerTiling{};
  result.kernel = ch.kernel;
  result.shape = {ch.rows, ch.cols, ch.chs, input_follows_oc ? ch.chs : ch.in_chs};
  result.l1_bytes = static_cast<uint32_t>(cursor);
  std::vector<TileTime> times;
  times.reserve(n_tiles);
  std::array<long long, 4> in_key{-1, -1, -1, -1}, w_key{-1, -1, -1, -1};
  long long rq_key = -1;
  int in_slot = 1, w_slot = 1, rq_slot = 1, out_slot = 1;
  const DmaCost& dma = target_.l2_l1;
  const uint32_t seg = placement_.params_l2_offset;
  Tile tile;
  for (std::size_t oi = 0; oi < oc_t.size(); ++oi) {
    for (std::size_t ri = 0; ri < row_t.size(); ++ri) {
      for (std::size_t ci = 0; ci < col_t.size(); ++ci) {
        for (std::size_t ii = 0; ii < ic_t.size(); ++ii) {
          const Span1 oc = oc_t[oi];
          const Span1 ic = input_follows_oc ? oc : ic_t[ii];
          tile.dma_in.clear();
          tile.dma_out.clear();
          tile.buffers.clear();
          tile.out_row_begin = row_t[ri].begin, tile.out_rows = row_t[ri].size;
          tile.out_col_begin = col_t[ci].begin, tile.out_cols = col_t[ci].size;
          tile.out_ch_begin = oc.begin, tile.out_chs = oc.size;
          tile.in_ch_begin = ic.begin, tile.in_chs = ic.size;
          tile.in_ch_first = ii == 0;
          tile.in_ch_last = ii + 1 == ic_t.size();
          if (is_linear) {
            tile.in_row_begin = 0, tile.in_rows = 1, tile.in_col_begin = 0, tile.in_cols = 1;
          } else {
            tile.in_row_begin = ey[ri].begin, tile.in_rows = ey[ri].size;
            tile.in_col_begin = ex[ci].begin, tile.in_cols = ex[ci].size;
          }
          const int ich = is_linear ? in_channels : ic.size;
          const Region in_region{tile.in_row_begin, tile.in_rows, tile.in_col_begin,
                                 tile.in_cols,      ic.begin,     ich};

          // Input(s).
          const std::array<long long, 4> ik{static_cast<long long>(ri), static_cast<long long>(ci),
                                            static_cast<long long>(input_follows_oc ? oi : ii), 0};
          if (ik != in_key) {
            in_key = ik;
            in_slot = slots(input_loads) == 2 ? 1 - in_slot : 0;
            if (is_linear) {
              tile.dma_in.push_back(l2_to_l1_flat(placement_.input_l2_offsets[0], in_at[in_slot],
                                                  static_cast<uint64_t>(in_channels) * in_elem));
            } else {
              tile.dma_in.push_back(l2_to_l1(placement_.input_l2_offsets[0], in_->shape.w,
                                             in_->shape.c, in_elem, in_region, in_at[in_slot]));
              if (is_add) {
                const ir::Tensor& in2 = graph_.tensor(op_.inputs.at(1));
                tile.dma_in.push_back(l2_to_l1(placement_.input_l2_offsets[1], in2.shape.w,
                                               in2.shape.c, kernels::dtype_bytes(in2.dtype),
                                               in_region, in2_at[in_slot]));
              }
            }
          }
          const uint64_t this_in_bytes =
              static_cast<uint64_t>(tile.in_rows) * tile.in_cols * ich * in_elem;
          tile.buffers.push_back({BufferKind::input, in_at[in_slot],
                                  static_cast<uint32_t>(this_in_bytes),
                                  static_cast<uint8_t>(in_slot), 0});
          if (is_add) {
            tile.buffers.push_back({BufferKind::input2, in2_at[in_slot],
                                    static_cast<uint32_t>(this_in_bytes),
                                    static_cast<uint8_t>(in_slot), 0});
          }

          // Weights.
          if (w_bytes) {
            uint64_t tw = 0;
            const std::array<long long, 4> wk{static_cast<long long>(oi),
                                              static_cast<long long>(ii), 0, 0};
            const bool load = wk != w_key;
            if (load) {
              w_key = wk;
              w_slot = slots(weight_loads) == 2 ? 1 - w_slot : 0;
            }
            const uint64_t wbase = seg + layout_.weights_offset;
            Transfer t;
            if (is_linear) {
              tw = static_cast<uint64_t>(oc.size) * in_channels;
              t = l2_to_l1_flat(wbase + static_cast<uint64_t>(oc.begin) * in_channels, w_at[w_slot],
                                tw);
            } else if (dense_conv) {
              const uint64_t cin = static_cast<uint64_t>(in_channels);
              tw = static_cast<uint64_t>(oc.size) * k_area * ic.size;
              t = make_transfer(MemLevel::l2, wbase + oc.begin * k_area * cin + ic.begin,
                                MemLevel::l1, w_at[w_slot], ic.size, k_area, cin, ic.size, oc.size,
                                k_area * cin, static_cast<uint64_t>(k_area) * ic.size);
            } else if (depthwise) {
              tw = static_cast<uint64_t>(oc.size) * k_area;
              t = l2_to_l1_flat(wbase + static_cast<uint64_t>(oc.begin) * k_area, w_at[w_slot], tw);
            } else if (is_conv_pool) {
              const auto& cv = op_.conv_pool().conv;
              const uint64_t filter = static_cast<uint64_t>(cv.k_h) * cv.k_w * cv.in_c;
              tw = static_cast<uint64_t>(oc.size / copies) * filter;
              t = l2_to_l1_flat(wbase + static_cast<uint64_t>(oc.begin / copies) * filter,
                                w_at[w_slot], tw);
            } else {
              tw = layout_.weights_bytes;
              t = l2_to_l1_flat(wbase, w_at[w_slot], tw);
            }
            if (load) tile.dma_in.push_back(t);
            tile.buffers.push_back({BufferKind::weights, w_at[w_slot], static_cast<uint32_t>(tw),
                                    static_cast<uint8_t>(w_slot), 0});
          }

          // Requant and bias, loaded with each output-channel tile.
          const bool new_oc = rq_key != static_cast<long long>(oi);
          if (new_oc) {
            rq_key = static_cast<long long>(oi);
            rq_slot = slots(rq_loads) == 2 ? 1 - rq_slot : 0;
          }
          if (rq_bytes) {
            const uint64_t n = rq_ch == 1 ? 1 : oc.size;
            const uint64_t first = rq_ch == 1 ? 0 : oc.begin;
            if (new_oc) {
              tile.dma_in.push_back(make_transfer(
                  MemLevel::l2, seg + layout_.mul_offset + first * 8, MemLevel::l1, rq_at[rq_slot],
                  n * 8, 2, layout_.add_offset - layout_.mul_offset, n * 8, 1, 0, 0));
            }
            tile.buffers.push_back({BufferKind::requant, rq_at[rq_slot],
                                    static_cast<uint32_t>(n * 16), static_cast<uint8_t>(rq_slot),
                                    0});
          }
          if (bias_bytes) {
            if (new_oc) {
              tile.dma_in.push_back(l2_to_l1_flat(seg + layout_.bias_offset + oc.begin * 4ull,
                                                  b_at[rq_slot], oc.size * 4ull));
            }
            tile.buffers.push_back({BufferKind::bias, b_at[rq_slot],
                                    static_cast<uint32_t>(oc.size * 4),
                                    static_cast<uint8_t>(rq_slot), 0});
          }

          // Output / partial sums.
          const uint64_t tile_pixels = static_cast<uint64_t>(tile.out_rows) * tile.out_cols;
          if (tile.in_ch_last) {
            out_slot = slots(out_tiles) == 2 ? 1 - out_slot : 0;
            tile.slot = static_cast<uint8_t>(out_slot);
            tile.buffers.push_back({BufferKind::output, out_at[out_slot],
                                    static_cast<uint32_t>(tile_pixels * oc.size * out_elem),
                                    static_cast<uint8_t>(out_slot), 0});
            if (is_linear) {
              tile.dma_out.push_back(make_transfer(
                  MemLevel::l1, out_at[out_slot], MemLevel::l2,
                  placement_.output_l2_offset + static_cast<uint64_t>(oc.begin) * out_elem,
                  static_cast<uint64_t>(oc.size) * out_elem, 1, 0, 0, 1, 0, 0));
            } else {
              tile.dma_out.push_back(
                  l1_to_l2(out_at[out_slot], placement_.output_l2_offset, out_->shape.w,
                           out_->shape.c, out_elem,
                           {tile.out_row_begin, tile.out_rows, tile.out_col_begin, tile.out_cols,
                            oc.begin, oc.size}));
            }
          } else {
            tile.slot = 0;
          }
          if (psum_bytes) {
            tile.buffers.push_back({BufferKind::psum, psum_at[0],
                                    static_cast<uint32_t>(tile_pixels * oc.size * 4), 0, 0});
          }

          // Kernel params and compute time.
          double compute = 0;
          if (is_conv) {
            kernels::Conv2dParams tp = op_.conv();
            tp.in_h = tile.in_rows, tp.in_w = tile.in_cols;
            tp.pad_top = ey[ri].pad_lo, tp.pad_bottom = ey[ri].pad_hi;
            tp.pad_left = ex[ci].pad_lo, tp.pad_right = ex[ci].pad_hi;
            tp.out_h = tile.out_rows, tp.out_w = tile.out_cols, tp.out_c = oc.size;
            if (dense_conv) tp.in_c = ic.size;
            if (depthwise) tp.in_c = oc.size, tp.groups = oc.size;
            if (!tile.in_ch_last) tp.out_type = DType::i32;
            compute = conv2d_cycles(target_, ch.kernel, tp, !tile.in_ch_first);
            if (scratch_per_core) {
              tile.buffers.push_back({BufferKind::im2col, im2col_at[0],
                                      static_cast<uint32_t>(scratch_per_core * target_.cores), 0,
                                      static_cast<uint32_t>(scratch_per_core)});
            }
            tile.params = tp;
          } else if (is_conv_pool) {
            kernels::Conv2dMaxpoolParams tp = op_.conv_pool();
            tp.conv.in_h = tile.in_rows, tp.conv.in_w = tile.in_cols;
            tp.conv.pad_top = ey[ri].pad_lo, tp.conv.pad_bottom = ey[ri].pad_hi;
            tp.conv.pad_left = ex[ci].pad_lo, tp.conv.pad_right = ex[ci].pad_hi;
            tp.conv.out_h = map_y[ri].size, tp.conv.out_w = map_x[ci].size;
            tp.conv.out_c = oc.size / copies;
            tp.pool.in_h = map_y[ri].size, tp.pool.in_w = map_x[ci].size, tp.pool.c = oc.size;
            tp.pool.pad_top = map_y[ri].pad_lo, tp.pool.pad_bottom = map_y[ri].pad_hi;
            tp.pool.pad_left = map_x[ci].pad_lo, tp.pool.pad_right = map_x[ci].pad_hi;
            tp.pool.out_h = tile.out_rows, tp.pool.out_w = tile.out_cols;
            compute = conv2d_maxpool_cycles(target_, tp);
            tile.buffers.push_back({BufferKind::im2col, im2col_at[0],
                                    static_cast<uint32_t>(scratch_per_core * target_.cores), 0,
                                    static_cast<uint32_t>(scratch_per_core)});
            tile.params = tp;
          } else if (is_pool) {
            kernels::Pool2dParams tp = op_.pool();
            tp.in_h = tile.in_rows, tp.in_w = tile.in_cols, tp.c = oc.size;
            tp.pad_top = ey[ri].pad_lo, tp.pad_bottom = ey[ri].pad_hi;
            tp.pad_left = ex[ci].pad_lo, tp.pad_right = ex[ci].pad_hi;
            tp.out_h = tile.out_rows, tp.out_w = tile.out_cols;
            compute = pool_cycles(target_, tp);
            tile.params = tp;
          } else if (is_add) {
            kernels::AddParams tp = op_.add();
            tp.pixels = tile.out_rows * tile.out_cols;
            tp.c = oc.size;
            compute = add_cycles(target_, tp);
            tile.params = tp;
          } else {
            kernels::LinearParams tp = op_.linear();
            tp.out_features = oc.size;
            compute = linear_cycles(target_, tp);
            tile.params = tp;
          }
          TileTime time{compute, 0, 0};
          for (const Transfer& t : tile.dma_in) time.dma_in += transfer_cycles(dma, t);
          for (const Transfer& t : tile.dma_out) time.dma_out += transfer_cycles(dma, t);
          tile.time = time;
          times.push_back(time);
          result.compute_cycles += time.compute;
          result.dma_in_cycles += time.dma_in;
          result.dma_out_cycles += time.dma_out;
          if (keep) result.tiles.push_back(tile);
        }
      }
    }
  }
  result.double_buffered = ch.double_buffer;
  result.total_cycles = ch.double_buffer ? pipeline_cycles(times) : serial_cycles(times);
  return true;
}

LayerTiling LayerTiler::run() {
  const std::vector<Choice> choices = candidates();
  LayerTiling best;
  best.total_cycles = std::numeric_limits<double>::infinity();
  Choice best_choice;
  int tried = 0;
  LayerTiling trial;
  for (const Choice& c : choices) {
    if (!build(c, false, trial)) continue;
    ++tried;
    if (trial.total_cycles < best.total_cycles) {
      best = trial;
      best_choice = c;
    }
  }
  if (tried == 0) {
    fail(ErrorCode::does_not_fit,
         "layer '{}' ({}) fits no tiling: it needs at least {} bytes of L1, the budget is {} bytes",
         op_.name, ir::op_type_name(op_.type), min_bytes_needed_, target_.l1_budget_bytes);
  }
  LayerTiling final_tiling;
  WREN_ASSERT(build(best_choice, true, final_tiling));
  final_tiling.candidates_tried = tried;
  return final_tiling;
}

}  // namespace

ParamLayout param_layout(const ir::Op& op) {
  ParamLayout l;
  if (op.type == ir::OpType::add || op.type == ir::OpType::maxpool) return l;  // no constants
  uint64_t cursor = 0;
  l.weights_offset = 0;
  l.weights_bytes = static_cast<uint32_t>(op.weights.size());
  cursor = align_up(l.weights_bytes, 8);
  if (!op.rq.mul.empty()) {
    l.requant_channels = static_cast<int>(op.rq.mul.size());
    l.requant_bytes = static_cast<uint32_t>(op.rq.mul.size() * 8);
    l.mul_offset = static_cast<uint32_t>(cursor);
    cursor += l.requant_bytes;
    l.add_offset = static_cast<uint32_t>(cursor);
    cursor += l.requant_bytes;
  }
  if (!op.bias.empty()) {
    l.bias_offset = static_cast<uint32_t>(cursor);
    l.bias_bytes = static_cast<uint32_t>(op.bias.size() * 4);
    cursor = align_up(cursor + l.bias_bytes, 8);
  }
  l.bytes = static_cast<uint32_t>(cursor);
  return l;
}

LayerTiling tile_layer(const ir::Graph& graph, int op_index, const Target& target,
                       const LayerPlacement& placement) {
  return LayerTiler(graph, op_index, target, placement).run();
}

}  // namespace wren::backend
