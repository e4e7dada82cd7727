#include "engine.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "tile_space.h"
#include "transfers.h"
#include "wren/base/error.h"

namespace wren::backend::tiling {
namespace {

constexpr int kMaxTilesPerLayer = 4096;

using Slots = std::array<uint32_t, 2>;  // L1 offset of slot 0 and 1 (equal when one slot)

bool contains(const std::vector<kernels::KernelId>& ids, kernels::KernelId id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

int next_slot(int slot, int slots) {
  return slots == 2 ? 1 - slot : 0;
}

}  // namespace

// One candidate's geometry and L1 layout.
struct TilingEngine::Layout {
  TileCandidate c;
  std::vector<Span> rows, cols, out_chs, in_chs;  // tiles of each dimension
  bool in_follows_out = false;                    // in_chs unused: each tile's are its out_chs
  std::vector<Extent> in_rows, in_cols;           // per row / column tile
  BufferSizes sizes;
  std::array<Slots, 2> in_at{};  // per activation input
  Slots w_at{}, rq_at{}, b_at{}, out_at{};
  uint32_t psum_at = 0, im2col_at = 0;
  int input_slots = 1, weight_slots = 1, rq_slots = 1, out_slots = 1;
  uint64_t l1_bytes = 0;
  std::size_t n_tiles = 0;
};

TilingEngine::TilingEngine(const ir::Graph& graph, int op_index, const Target& target,
                           const LayerPlacement& placement)
    : op_(graph.ops.at(static_cast<std::size_t>(op_index))),
      target_(target),
      placement_(placement),
      ctx_{graph, op_, target, param_layout(op_)},
      desc_(make_op_descriptor(ctx_)),
      inputs_(desc_->inputs()),
      output_(desc_->output()),
      dims_(desc_->dims()),
      space_(make_tile_space(dims_, desc_->kernels())) {
  WREN_ASSERT(placement_.input_l2_offsets.size() == op_.inputs.size());
  WREN_ASSERT(inputs_.size() == op_.inputs.size() && !inputs_.empty() && inputs_.size() <= 2);
}

TilingEngine::~TilingEngine() = default;

std::optional<TilingEngine::Layout> TilingEngine::lay_out(const TileCandidate& c) {
  // A candidate outside the descriptor's dimensions is no tiling of the layer.
  const TileShape& s = c.shape;
  const DimTiling& od = dims_.out_chs;
  const int in_channels = inputs_.front().c;
  if (!contains(space_.kernels, c.kernel)) return std::nullopt;
  if (s.out_rows < 1 || s.out_rows > output_.h || s.out_cols < 1 || s.out_cols > output_.w)
    return std::nullopt;
  if (s.out_chs < 1 || s.out_chs > output_.c || s.out_chs % od.unit != 0) return std::nullopt;
  if ((!dims_.rows.tiled && s.out_rows != output_.h) ||
      (!dims_.cols.tiled && s.out_cols != output_.w) ||
      (!od.tiled && s.out_chs != od.extent * od.unit))
    return std::nullopt;
  switch (dims_.in_chs) {
    case InChannels::whole:
      if (s.in_chs != dims_.in_ch_extent) return std::nullopt;
      break;
    case InChannels::follow_out:
      if (s.in_chs != s.out_chs) return std::nullopt;
      break;
    case InChannels::partial_sums:
    case InChannels::partial_sums_last_resort:
      if (s.in_chs < 1 || s.in_chs > in_channels) return std::nullopt;
      break;
  }

  Layout l;
  l.c = c;
  l.rows = split_even(output_.h, s.out_rows);
  l.cols = split_even(output_.w, s.out_cols);
  l.out_chs = split_even(output_.c, s.out_chs);
  l.in_follows_out = dims_.in_chs == InChannels::follow_out;
  const bool partial = dims_.in_chs == InChannels::partial_sums ||
                       dims_.in_chs == InChannels::partial_sums_last_resort;
  l.in_chs = partial ? split_even(in_channels, s.in_chs) : std::vector<Span>{{0, in_channels}};
  l.n_tiles = l.out_chs.size() * l.rows.size() * l.cols.size() * l.in_chs.size();
  if (l.n_tiles > static_cast<std::size_t>(kMaxTilesPerLayer)) return std::nullopt;

  TileMaxima m;
  for (Span r : l.rows) {
    l.in_rows.push_back(desc_->input_extent(Axis::rows, r));
    if (l.in_rows.back().size <= 0) return std::nullopt;
    m.in_rows = std::max(m.in_rows, l.in_rows.back().size);
  }
  for (Span col : l.cols) {
    l.in_cols.push_back(desc_->input_extent(Axis::cols, col));
    if (l.in_cols.back().size <= 0) return std::nullopt;
    m.in_cols = std::max(m.in_cols, l.in_cols.back().size);
  }
  m.out_rows = s.out_rows, m.out_cols = s.out_cols;
  m.out_chs = l.out_chs.front().size;
  m.in_chs = l.in_follows_out ? m.out_chs : l.in_chs.front().size;
  m.partial_sums = l.in_chs.size() > 1;
  l.sizes = desc_->buffers(c, m);

  // Loads per buffer in tile order (oc, row, col, ic) decide one or two slots.
  const std::size_t n_spatial = l.rows.size() * l.cols.size();
  const std::size_t input_loads = l.in_follows_out                   ? l.out_chs.size() * n_spatial
                                  : n_spatial * l.in_chs.size() == 1 ? 1
                                                                     : l.n_tiles;
  const std::size_t weight_loads = l.in_chs.size() == 1 ? l.out_chs.size() : l.n_tiles;
  const std::size_t rq_loads = l.out_chs.size();
  const std::size_t out_tiles = l.out_chs.size() * n_spatial;
  const auto slots = [&](std::size_t loads) { return c.double_buffer && loads > 1 ? 2 : 1; };
  l.input_slots = slots(input_loads);
  l.weight_slots = slots(weight_loads);
  l.rq_slots = slots(rq_loads);
  l.out_slots = slots(out_tiles);

  // L1 layout, in buffer-kind order.
  const uint32_t align = target_.l1_alignment_bytes;
  uint64_t cursor = 0;
  const auto place = [&](uint64_t bytes, int count) {
    Slots at{0, 0};
    for (int i = 0; i < count; ++i) {
      at[i] = static_cast<uint32_t>(std::min<uint64_t>(cursor, UINT32_MAX));
      cursor = align_up(cursor + bytes, align);
    }
    if (count == 1) at[1] = at[0];
    return at;
  };
  l.in_at[0] = place(l.sizes.input, l.input_slots);
  if (inputs_.size() == 2) l.in_at[1] = place(l.sizes.input2, l.input_slots);
  if (l.sizes.weights) l.w_at = place(l.sizes.weights, l.weight_slots);
  if (l.sizes.requant) l.rq_at = place(l.sizes.requant, l.rq_slots);
  if (l.sizes.bias) l.b_at = place(l.sizes.bias, l.rq_slots);
  l.out_at = place(l.sizes.output, l.out_slots);
  if (l.sizes.psum) l.psum_at = place(l.sizes.psum, 1)[0];
  if (l.sizes.im2col_per_core) l.im2col_at = place(l.sizes.im2col_per_core * target_.cores, 1)[0];
  l.l1_bytes = cursor;
  min_bytes_needed_ = std::min(min_bytes_needed_, cursor);
  if (cursor > target_.l1_budget_bytes) return std::nullopt;
  return l;
}

// What each slot holds while the tiles run in order: a buffer is transferred
// only when its content changes, into the other slot when it has two.
struct TilingEngine::Residency {
  std::array<long long, 3> in_key{-1, -1, -1};  // row tile, column tile, channel tile
  std::array<long long, 2> w_key{-1, -1};       // output, input channel tile
  long long rq_key = -1;                        // output channel tile
  int in_slot = 1, w_slot = 1, rq_slot = 1, out_slot = 1;
};

// One tile's position in the candidate's dimensions.
struct TilingEngine::TileIndex {
  std::size_t oi = 0, ri = 0, ci = 0, ii = 0;
  Span oc, ic;  // output and input channels (ic = oc when they follow)
};

void TilingEngine::add_inputs(const Layout& l, const TileIndex& at, Residency& r,
                              Tile& tile) const {
  const std::array<long long, 3> key{static_cast<long long>(at.ri), static_cast<long long>(at.ci),
                                     static_cast<long long>(l.in_follows_out ? at.oi : at.ii)};
  const Region region{tile.in_row_begin, tile.in_rows, tile.in_col_begin,
                      tile.in_cols,      at.ic.begin,  at.ic.size};
  if (key != r.in_key) {
    r.in_key = key;
    r.in_slot = next_slot(r.in_slot, l.input_slots);
    for (std::size_t k = 0; k < inputs_.size(); ++k) {
      const ActivationView& v = inputs_[k];
      tile.dma_in.push_back(l2_to_l1(placement_.input_l2_offsets[k], v.w, v.c, v.elem, region,
                                     l.in_at[k][r.in_slot]));
    }
  }
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    const uint64_t bytes =
        activation_bytes(tile.in_rows, tile.in_cols, at.ic.size, inputs_[k].elem);
    tile.buffers.push_back({k == 0 ? BufferKind::input : BufferKind::input2, l.in_at[k][r.in_slot],
                            static_cast<uint32_t>(bytes), static_cast<uint8_t>(r.in_slot), 0});
  }
}

void TilingEngine::add_constants(const Layout& l, const TileIndex& at, Residency& r,
                                 Tile& tile) const {
  const uint32_t seg = placement_.params_l2_offset;
  const ParamLayout& layout = ctx_.layout;
  if (l.sizes.weights) {
    const std::array<long long, 2> key{static_cast<long long>(at.oi),
                                       static_cast<long long>(at.ii)};
    const bool load = key != r.w_key;
    if (load) {
      r.w_key = key;
      r.w_slot = next_slot(r.w_slot, l.weight_slots);
    }
    const WeightSlice w =
        desc_->weights(at.oc, at.ic, seg + layout.weights_offset, l.w_at[r.w_slot]);
    if (load) tile.dma_in.push_back(w.transfer);
    tile.buffers.push_back({BufferKind::weights, l.w_at[r.w_slot], static_cast<uint32_t>(w.bytes),
                            static_cast<uint8_t>(r.w_slot), 0});
  }

  // Requant and bias, loaded with each output-channel tile.
  const bool new_oc = r.rq_key != static_cast<long long>(at.oi);
  if (new_oc) {
    r.rq_key = static_cast<long long>(at.oi);
    r.rq_slot = next_slot(r.rq_slot, l.rq_slots);
  }
  const Span oc = at.oc;
  if (l.sizes.requant) {
    const int rq_ch = layout.requant_channels;
    const uint64_t n = rq_ch == 1 ? 1 : oc.size;
    const uint64_t first = rq_ch == 1 ? 0 : oc.begin;
    if (new_oc) {
      tile.dma_in.push_back(make_transfer(MemLevel::l2, seg + layout.mul_offset + first * 8,
                                          MemLevel::l1, l.rq_at[r.rq_slot], n * 8, 2,
                                          layout.add_offset - layout.mul_offset, n * 8, 1, 0, 0));
    }
    tile.buffers.push_back({BufferKind::requant, l.rq_at[r.rq_slot], static_cast<uint32_t>(n * 16),
                            static_cast<uint8_t>(r.rq_slot), 0});
  }
  if (l.sizes.bias) {
    if (new_oc) {
      tile.dma_in.push_back(l2_to_l1_flat(seg + layout.bias_offset + oc.begin * 4ull,
                                          l.b_at[r.rq_slot], oc.size * 4ull));
    }
    tile.buffers.push_back({BufferKind::bias, l.b_at[r.rq_slot], static_cast<uint32_t>(oc.size * 4),
                            static_cast<uint8_t>(r.rq_slot), 0});
  }
}

void TilingEngine::add_output(const Layout& l, const TileIndex& at, Residency& r,
                              Tile& tile) const {
  const Span oc = at.oc;
  const uint64_t tile_pixels = static_cast<uint64_t>(tile.out_rows) * tile.out_cols;
  if (tile.in_ch_last) {
    r.out_slot = next_slot(r.out_slot, l.out_slots);
    tile.slot = static_cast<uint8_t>(r.out_slot);
    tile.buffers.push_back({BufferKind::output, l.out_at[r.out_slot],
                            static_cast<uint32_t>(tile_pixels * oc.size * output_.elem),
                            static_cast<uint8_t>(r.out_slot), 0});
    tile.dma_out.push_back(l1_to_l2(
        l.out_at[r.out_slot], placement_.output_l2_offset, output_.w, output_.c, output_.elem,
        {tile.out_row_begin, tile.out_rows, tile.out_col_begin, tile.out_cols, oc.begin, oc.size}));
  } else {
    tile.slot = 0;  // partial sums stay in L1
  }
  if (l.sizes.psum) {
    tile.buffers.push_back(
        {BufferKind::psum, l.psum_at, static_cast<uint32_t>(tile_pixels * oc.size * 4), 0, 0});
  }
  if (l.sizes.im2col_per_core) {
    tile.buffers.push_back({BufferKind::im2col, l.im2col_at,
                            static_cast<uint32_t>(l.sizes.im2col_per_core * target_.cores), 0,
                            static_cast<uint32_t>(l.sizes.im2col_per_core)});
  }
}

TilingEngine::TileIndex TilingEngine::index_at(const Layout& l, std::size_t oi, std::size_t ri,
                                               std::size_t ci, std::size_t ii) {
  TileIndex at{oi, ri, ci, ii, l.out_chs[oi], l.in_chs[ii]};
  if (l.in_follows_out) at.ic = at.oc;
  return at;
}

TileSite TilingEngine::site_at(const Layout& l, const TileIndex& at) const {
  TileSite site;
  site.kernel = l.c.kernel;
  site.out_rows = l.rows[at.ri], site.out_cols = l.cols[at.ci];
  site.out_chs = at.oc, site.in_chs = at.ic;
  site.in_rows = l.in_rows[at.ri], site.in_cols = l.in_cols[at.ci];
  site.in_ch_first = at.ii == 0;
  site.in_ch_last = at.ii + 1 == l.in_chs.size();
  return site;
}

double TilingEngine::compute_cycles(const TileSite& site) {
  const TileCostKey key = desc_->cost_key(site);
  const auto it = compute_cycles_.find(key);
  if (it != compute_cycles_.end()) return it->second;
  const double cycles = desc_->kernel(site).compute_cycles;
  compute_cycles_.emplace(key, cycles);
  return cycles;
}

void TilingEngine::build_tiles(const Layout& l, bool keep, LayerTiling& result) {
  result = LayerTiling{};
  result.kernel = l.c.kernel;
  result.shape = l.c.shape;
  result.l1_bytes = static_cast<uint32_t>(l.l1_bytes);
  std::vector<TileTime> times;
  times.reserve(l.n_tiles);
  Residency resident;
  Tile tile;
  for (std::size_t oi = 0; oi < l.out_chs.size(); ++oi) {
    for (std::size_t ri = 0; ri < l.rows.size(); ++ri) {
      for (std::size_t ci = 0; ci < l.cols.size(); ++ci) {
        for (std::size_t ii = 0; ii < l.in_chs.size(); ++ii) {
          const TileIndex at = index_at(l, oi, ri, ci, ii);
          const TileSite site = site_at(l, at);

          tile.dma_in.clear();
          tile.dma_out.clear();
          tile.buffers.clear();
          tile.out_row_begin = site.out_rows.begin, tile.out_rows = site.out_rows.size;
          tile.out_col_begin = site.out_cols.begin, tile.out_cols = site.out_cols.size;
          tile.out_ch_begin = at.oc.begin, tile.out_chs = at.oc.size;
          tile.in_ch_begin = at.ic.begin, tile.in_chs = at.ic.size;
          tile.in_ch_first = site.in_ch_first, tile.in_ch_last = site.in_ch_last;
          tile.in_row_begin = site.in_rows.begin, tile.in_rows = site.in_rows.size;
          tile.in_col_begin = site.in_cols.begin, tile.in_cols = site.in_cols.size;
          add_inputs(l, at, resident, tile);
          add_constants(l, at, resident, tile);
          add_output(l, at, resident, tile);

          TileTime time{0, 0, 0};
          if (keep) {
            TileKernel k = desc_->kernel(site);
            tile.params = std::move(k.params);
            time.compute = k.compute_cycles;
          } else {
            time.compute = compute_cycles(site);
          }
          for (const Transfer& t : tile.dma_in) {
            time.dma_in += transfer_cycles(target_.l2_l1, t);
            time.issue += transfer_issue_cycles(target_.l2_l1, t);
          }
          for (const Transfer& t : tile.dma_out) {
            time.dma_out += transfer_cycles(target_.l2_l1, t);
            time.issue += transfer_issue_cycles(target_.l2_l1, t);
          }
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
  result.double_buffered = l.c.double_buffer;
  result.total_cycles = layer_cycles(target_, times, l.c.double_buffer);
}

std::optional<uint32_t> TilingEngine::l1_bytes(const TileCandidate& c) {
  const std::optional<Layout> l = lay_out(c);
  if (!l) return std::nullopt;
  return static_cast<uint32_t>(l->l1_bytes);
}

std::optional<CandidateCost> TilingEngine::evaluate(const TileCandidate& c) {
  const std::optional<Layout> l = lay_out(c);
  if (!l) return std::nullopt;
  LayerTiling t;
  build_tiles(*l, false, t);
  return CandidateCost{t.l1_bytes, t.total_cycles};
}

// Every tile computes, however the DMA overlaps: the layer's own cycles plus
// its tiles' compute bound its time from below. The tiles are summed by
// cost class per dimension (TileCostKey), not one by one.
std::optional<double> TilingEngine::cycles_lower_bound(const TileCandidate& c) {
  const std::optional<Layout> l = lay_out(c);
  if (!l) return std::nullopt;
  struct Class {
    TileCostKey key;
    std::size_t first = 0;  // the class's first tile along the dimension
    double tiles = 0;
  };
  // The classes along one dimension: tile i of it, the other dimensions' first.
  const auto classes = [&](std::size_t n, const auto& index) {
    std::vector<Class> out;
    for (std::size_t i = 0; i < n; ++i) {
      const TileCostKey key = desc_->cost_key(site_at(*l, index(i)));
      const auto same =
          std::find_if(out.begin(), out.end(), [&](const Class& k) { return k.key == key; });
      if (same != out.end())
        same->tiles += 1;
      else
        out.push_back({key, i, 1});
    }
    return out;
  };
  const std::vector<Class> ocs =
      classes(l->out_chs.size(), [&](std::size_t i) { return index_at(*l, i, 0, 0, 0); });
  const std::vector<Class> rows =
      classes(l->rows.size(), [&](std::size_t i) { return index_at(*l, 0, i, 0, 0); });
  const std::vector<Class> cols =
      classes(l->cols.size(), [&](std::size_t i) { return index_at(*l, 0, 0, i, 0); });
  const std::vector<Class> ics =
      classes(l->in_chs.size(), [&](std::size_t i) { return index_at(*l, 0, 0, 0, i); });
  double compute = 0;
  for (const Class& o : ocs)
    for (const Class& r : rows)
      for (const Class& k : cols)
        for (const Class& i : ics)
          compute += o.tiles * r.tiles * k.tiles * i.tiles *
                     compute_cycles(site_at(*l, index_at(*l, o.first, r.first, k.first, i.first)));
  // Summed in another order than evaluate(): shaved against its rounding.
  return (target_.cost.layer_cycles + compute) * (1 - 1e-9);
}

std::optional<LayerTiling> TilingEngine::tiling(const TileCandidate& c) {
  const std::optional<Layout> l = lay_out(c);
  if (!l) return std::nullopt;
  LayerTiling t;
  build_tiles(*l, true, t);
  return t;
}

}  // namespace wren::backend::tiling
