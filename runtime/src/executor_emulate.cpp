// Emulate mode: the plan tile by tile on the emulated memories, DMA and
// cluster, as executor.h describes (prefetch, double buffering, guards).
#include "wren/base/error.h"
#include "wren/runtime/executor.h"

namespace wren::runtime {

void Executor::run_emulate() {
  DmaEngine& dma = *dma_;
  // Prologue: the first node's weights prefetch (nothing runs before it).
  DmaCounters before = dma.counters();
  dma.issue(bound_.nodes.front().l3_prefetch);
  dma.wait_all();
  DmaCounters after = dma.counters();
  DmaDirectionCounts l3_for_next = (after - before).at(MemLevel::l3, MemLevel::l2);

  for (std::size_t ni = 0; ni < bound_.nodes.size(); ++ni) {
    const BoundNode& node = bound_.nodes[ni];
    LayerCounters& counters = result_.counters[ni];
    before = after;
    const uint64_t forks_before = team_->fork_count();
    // The next node's weights stream in while this one computes.
    if (ni + 1 < bound_.nodes.size()) dma.issue(bound_.nodes[ni + 1].l3_prefetch);
    if (memories_.checked()) memories_.poison(MemLevel::l1, 0, bound_.arenas.l1_bytes);
    const std::span<const DmaTransfer> transfers = node.tile_transfers;
    const std::span<const KernelCall> calls = kernels_.node(ni);
    const auto dma_in = [&](const BoundTile& t) {
      return dma.issue(transfers.subspan(t.dma_in_begin, t.dma_in_count));
    };
    // Row bands (L3 tensors): tile ti starts band band_at[ti]'s staging.
    std::size_t next_band = 0;
    const auto starts_band = [&](std::size_t ti) {
      return next_band < node.bands.size() && node.bands[next_band].first_tile == ti;
    };
    DmaCounters band_loads;
    if (starts_band(0)) band_transition(node, next_band++, band_loads);
    DmaId next_in = dma_in(node.tiles[0]);
    // The dma_out ids of the previous tile and of the one before it.
    DmaId last_out{}, older_out{};
    for (std::size_t ti = 0; ti < node.tiles.size(); ++ti) {
      const BoundTile& tile = node.tiles[ti];
      if (ti > 0 && starts_band(ti)) {
        band_transition(node, next_band++, band_loads);
        next_in = dma_in(tile);
        last_out = older_out = DmaId{};
      }
      if (next_in.value != 0) dma.wait(next_in);
      if (tile.wait_previous_out && last_out.value != 0) dma.wait(last_out);
      // Tile ti - 2 used the same half of a double buffer: its output must be
      // out before this tile writes. The FIFO usually finished it already
      // (this tile's dma_in came after it); a tile without dma_in needs it.
      if (older_out > next_in) dma.wait(older_out);
      next_in = DmaId{};
      const BoundTile* following = ti + 1 < node.tiles.size() ? &node.tiles[ti + 1] : nullptr;
      // A band's first tile loads from staging its band transition fills.
      const bool band_next = following != nullptr && starts_band(ti + 1);
      const bool early = following != nullptr && following->dma_in_early && !band_next;
      if (early) next_in = dma_in(*following);
      if (memories_.checked()) guard_tile(node, ti, early);
      run_kernel_call(*team_, calls[ti], bases_, isa_);
      if (memories_.checked()) {
        try {
          memories_.verify_guards(MemLevel::l1, node.name);
        } catch (const Error& e) {
          fail(e.code(), "node {} tile {}: {}", ni, ti, e.what());
        }
      }
      counters.macs += tile.macs;
      const DmaId out = dma.issue(transfers.subspan(tile.dma_out_begin, tile.dma_out_count));
      older_out = last_out;
      if (out.value != 0) last_out = out;
      if (following != nullptr && !early && !band_next) next_in = dma_in(*following);
    }
    dma.wait_all();
    if (!node.bands.empty()) {
      dma.issue(node.bands.back().store);
      dma.wait_all();
    }
    if (memories_.checked()) memories_.clear_guards(MemLevel::l1);
    after = dma.counters();
    counters.dma = after - before;
    // This window's L3 traffic was the next node's prefetch.
    // Its band loads were this node's own.
    DmaDirectionCounts& l3_l2 = counters.dma.at(MemLevel::l3, MemLevel::l2);
    const DmaDirectionCounts& own = band_loads.at(MemLevel::l3, MemLevel::l2);
    const DmaDirectionCounts l3_here{l3_l2.bytes - own.bytes, l3_l2.transfers - own.transfers,
                                     l3_l2.rows - own.rows};
    l3_l2 = DmaDirectionCounts{l3_for_next.bytes + own.bytes, l3_for_next.transfers + own.transfers,
                               l3_for_next.rows + own.rows};
    l3_for_next = l3_here;
    counters.kernel_calls = team_->fork_count() - forks_before;
    collect(ni);
  }
}

void Executor::band_transition(const BoundNode& node, std::size_t band, DmaCounters& band_loads) {
  DmaEngine& dma = *dma_;
  // The previous band's tiles have written their rows to staging: store
  // them before this band's tiles overwrite it, then stage this band's input.
  dma.wait_all();
  if (band > 0) dma.issue(node.bands[band - 1].store);
  dma.issue(node.bands[band].load);
  dma.wait_all();
  for (const DmaTransfer& t : node.bands[band].load) band_loads.add(t);
}

void Executor::guard_tile(const BoundNode& node, std::size_t ti, bool next_in_flight) {
  live_.clear();
  const auto add = [&](const BoundTile& t) {
    for (const BoundBuffer& b : t.buffers) {
      if (b.present && b.bytes > 0) live_.push_back(BufferRange{b.offset, b.bytes});
    }
  };
  add(node.tiles[ti]);
  if (next_in_flight) add(node.tiles[ti + 1]);
  if (ti > 0) {
    // The previous tile's output may still be on its way to L2.
    const BoundBuffer& out = node.tiles[ti - 1].buffer(BufferKind::output);
    if (out.present && out.bytes > 0) live_.push_back(BufferRange{out.offset, out.bytes});
  }
  memories_.guard(MemLevel::l1, live_);
}

}  // namespace wren::runtime
