// The cycle-estimate report of a plan (`wren report`): per layer what was
// chosen (kernel, tiles), what it moves and what it costs, and network
// totals. Built from a verified plan only, so it explains exactly what the
// runtime will execute. Totals are sums of the layer rows (cycles, MACs,
// bytes moved) and peaks over them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "wren/backend/post_nodes.h"
#include "wren/schema/plan_generated.h"

namespace wren::backend {

struct LayerReport {
  std::string name, op, kernel;
  std::string in_shape, out_shape;  // "HxWxC"
  uint64_t macs = 0;
  uint64_t tiles = 0;
  std::string tile_shape;  // "rows x cols x out_chs / in_chs"
  uint64_t l1_bytes = 0;
  uint64_t dma_l2_to_l1_bytes = 0, dma_l1_to_l2_bytes = 0, dma_l3_to_l2_bytes = 0;
  uint64_t dma_l2_to_l3_bytes = 0;                             // row bands' output rows to L3
  uint64_t compute_cycles = 0, dma_cycles = 0, l3_cycles = 0;  // l3: prefetch + row bands
  uint64_t bands = 0;   // row bands (an input or output in L3), 0: none
  uint64_t cycles = 0;  // the node's share of the network time
  std::string bound;    // compute | dma | l3
  double mac_per_cycle = 0;
};

struct ReportTotals {
  uint64_t cycles = 0, macs = 0;
  double mac_per_cycle = 0, latency_ms = 0, fps = 0;
  uint64_t l1_peak_bytes = 0, l2_peak_bytes = 0, l3_bytes = 0, weight_bytes = 0;
  uint64_t dma_l2_to_l1_bytes = 0, dma_l1_to_l2_bytes = 0, dma_l3_to_l2_bytes = 0;
  uint64_t compute_cycles = 0, dma_cycles = 0;
  uint64_t tiles = 0;
  double cluster_hz = 0;
};

struct Report {
  std::string model, target;
  // What the cycle model was calibrated on (the target's [calibration]
  // table); "" for plans whose target text names none.
  std::string calibration;
  std::string tiler;  // the policy that tiled the plan ("wren" for plans older than the field)
  std::vector<LayerReport> layers;
  // Activations living in L3 ("name HxWxC N B"): L2 cannot hold them with
  // every weight in L3 (memory_placement.h); their layers run in row bands.
  std::vector<std::string> l3_tensors;
  ReportTotals total;
  std::string post_mode;                    // "" without post nodes
  std::vector<PostNodeSummary> post_nodes;  // perception chain, in order
};

Report make_report(const fb::Plan& plan);

std::string format_report_table(const Report& r);
// keys: model, target, tiler, calibration, layers[], total{...}, post_mode,
// post_nodes[{kind, parameters}]
std::string format_report_json(const Report& r);
std::string format_report_csv(const Report& r);  // one row per layer, then a "total" row

// PNG: per-layer compute vs DMA cycles (bars) above the L2 memory map over
// the layers. Written atomically; Error(io) on failure.
void write_report_plot(const fb::Plan& plan, const Report& r, const std::filesystem::path& png);

}  // namespace wren::backend
