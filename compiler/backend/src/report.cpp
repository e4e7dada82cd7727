#include "wren/backend/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "wren/backend/target.h"
#include "wren/kernels/kernel_id.h"

namespace wren::backend {
namespace {

std::string shape_text(const fb::Tensor* t) {
  return t ? fmt::format("{}x{}x{}", t->h(), t->w(), t->c()) : "?";
}

const char* bound_name(fb::Bound b) {
  switch (b) {
    case fb::Bound::compute: return "compute";
    case fb::Bound::dma: return "dma";
    case fb::Bound::l3: return "l3";
  }
  return "?";
}

uint64_t transfers_bytes(const flatbuffers::Vector<const fb::DmaTransfer*>* v) {
  uint64_t total = 0;
  if (!v) return 0;
  for (const fb::DmaTransfer* t : *v) {
    total += uint64_t{t->inner_bytes()} * t->count_1() * t->count_2();
  }
  return total;
}

// Every cycle figure says what it was calibrated on.
std::string calibration_line(const Report& r) {
  return r.calibration.empty()
             ? "cycles: estimates of a cycle model whose calibration the plan does not name\n"
             : fmt::format("cycles: estimates of the cycle model calibrated on {}\n",
                           r.calibration);
}

}  // namespace

Report make_report(const fb::Plan& plan) {
  Report r;
  r.model = plan.model_name() ? plan.model_name()->str() : "";
  r.target = plan.target() && plan.target()->name() ? plan.target()->name()->str() : "";
  // Before plans recorded it, wren's own policy was the only one.
  r.tiler = plan.tiler() && plan.tiler()->size() > 0 ? plan.tiler()->str() : "wren";
  const auto* tensors = plan.tensors();
  const auto tensor = [&](int id) -> const fb::Tensor* {
    if (!tensors || id < 0 || id >= static_cast<int>(tensors->size())) return nullptr;
    return tensors->Get(static_cast<flatbuffers::uoffset_t>(id));
  };
  if (plan.nodes()) {
    for (const fb::Node* node : *plan.nodes()) {
      LayerReport l;
      l.name = node->name() ? node->name()->str() : "";
      l.op = fb::EnumNameOpType(node->op());
      l.kernel =
          kernels::is_valid_kernel_id(node->kernel())
              ? std::string(kernels::kernel_name(static_cast<kernels::KernelId>(node->kernel())))
              : "invalid";
      if (node->inputs() && node->inputs()->size() > 0)
        l.in_shape = shape_text(tensor(node->inputs()->Get(0)));
      l.out_shape = shape_text(tensor(node->output()));
      l.macs = node->macs();
      l.tiles = node->tiles() ? node->tiles()->size() : 0;
      l.tile_shape = fmt::format("{}x{}x{}/{}", node->tile_out_rows(), node->tile_out_cols(),
                                 node->tile_out_chs(), node->tile_in_chs());
      l.l1_bytes = node->l1_bytes();
      if (node->tiles()) {
        for (const fb::Tile* t : *node->tiles()) {
          l.dma_l2_to_l1_bytes += transfers_bytes(t->dma_in());
          l.dma_l1_to_l2_bytes += transfers_bytes(t->dma_out());
        }
      }
      l.dma_l3_to_l2_bytes = transfers_bytes(node->l3_prefetch());
      uint64_t band_cycles = 0;
      if (const auto* bands = node->l3_bands()) {
        l.bands = bands->size();
        for (const fb::L3Band* b : *bands) {
          l.dma_l3_to_l2_bytes += transfers_bytes(b->load());
          l.dma_l2_to_l3_bytes += transfers_bytes(b->store());
          band_cycles += b->cycles();
        }
      }
      if (const fb::NodeCycles* c = node->cycles()) {
        l.compute_cycles = c->compute();
        l.dma_cycles = c->dma_in() + c->dma_out();
        l.l3_cycles = c->l3() + band_cycles;
        l.cycles = c->total();
        l.bound = bound_name(c->bound());
      }
      l.mac_per_cycle = l.cycles ? static_cast<double>(l.macs) / static_cast<double>(l.cycles) : 0;
      r.layers.push_back(l);
    }
  }
  if (plan.tensors()) {
    for (const fb::Tensor* x : *plan.tensors()) {
      if (x->level() != fb::MemLevel::l3) continue;
      r.l3_tensors.push_back(
          fmt::format("{} {} {} B", x->name() ? x->name()->str() : "", shape_text(x), x->bytes()));
    }
  }
  ReportTotals& t = r.total;
  for (const LayerReport& l : r.layers) {
    t.cycles += l.cycles;
    t.macs += l.macs;
    t.tiles += l.tiles;
    t.compute_cycles += l.compute_cycles;
    t.dma_cycles += l.dma_cycles;
    t.dma_l2_to_l1_bytes += l.dma_l2_to_l1_bytes;
    t.dma_l1_to_l2_bytes += l.dma_l1_to_l2_bytes;
    t.dma_l3_to_l2_bytes += l.dma_l3_to_l2_bytes;
    t.l1_peak_bytes = std::max(t.l1_peak_bytes, l.l1_bytes);
  }
  t.cluster_hz = plan.target() ? plan.target()->cluster_hz() : 0;
  if (plan.target() && plan.target()->description_toml())
    r.calibration = target_calibration(plan.target()->description_toml()->str());
  t.mac_per_cycle = t.cycles ? static_cast<double>(t.macs) / static_cast<double>(t.cycles) : 0;
  t.latency_ms = t.cluster_hz > 0 ? static_cast<double>(t.cycles) / t.cluster_hz * 1e3 : 0;
  t.fps = t.latency_ms > 0 ? 1e3 / t.latency_ms : 0;
  t.l2_peak_bytes = plan.l2_peak_bytes();
  t.l3_bytes = plan.l3_bytes();
  t.weight_bytes = plan.weights_bytes();
  r.post_nodes = summarize_post_nodes(plan);
  if (!r.post_nodes.empty()) r.post_mode = fb::EnumNamePerceptionMode(plan.post_mode());
  return r;
}

std::string format_report_table(const Report& r) {
  std::string s =
      fmt::format("plan of '{}' for target '{}', tiler '{}'\n", r.model, r.target, r.tiler);
  s += fmt::format(
      "{:<3} {:<18} {:<14} {:<22} {:<11} {:<11} {:>10} {:>5} {:<14} {:>6} {:>9} {:>9} {:>9} "
      "{:>10} {:>9} {:>9} {:>10} {:<7} {:>6}\n",
      "#", "layer", "op", "kernel", "in", "out", "MACs", "tiles", "tile r×c×o/i", "L1 B", "L2→L1 B",
      "L1→L2 B", "L3→L2 B", "compute", "dma", "l3", "cycles", "bound", "MAC/c");
  int i = 0;
  for (const LayerReport& l : r.layers) {
    s += fmt::format(
        "{:<3} {:<18} {:<14} {:<22} {:<11} {:<11} {:>10} {:>5} {:<14} {:>6} {:>9} {:>9} {:>9} "
        "{:>10} {:>9} {:>9} {:>10} {:<7} {:>6.2f}\n",
        i++, l.name.substr(0, 18), l.op, l.kernel, l.in_shape, l.out_shape, l.macs, l.tiles,
        l.tile_shape, l.l1_bytes, l.dma_l2_to_l1_bytes, l.dma_l1_to_l2_bytes, l.dma_l3_to_l2_bytes,
        l.compute_cycles, l.dma_cycles, l.l3_cycles, l.cycles, l.bound, l.mac_per_cycle);
  }
  const ReportTotals& t = r.total;
  s += fmt::format(
      "total: {} cycles, {} MACs, {:.2f} MAC/cycle, {:.3f} ms, {:.1f} frame/s at {:.0f} MHz\n",
      t.cycles, t.macs, t.mac_per_cycle, t.latency_ms, t.fps, t.cluster_hz / 1e6);
  s += fmt::format(
      "memory: L1 peak {} B, L2 peak {} B, L3 {} B, weights {} B; DMA L2→L1 {} B, L1→L2 {} B, "
      "L3→L2 {} B; "
      "{} tiles\n",
      t.l1_peak_bytes, t.l2_peak_bytes, t.l3_bytes, t.weight_bytes, t.dma_l2_to_l1_bytes,
      t.dma_l1_to_l2_bytes, t.dma_l3_to_l2_bytes, t.tiles);
  s += calibration_line(r);
  if (!r.l3_tensors.empty()) {
    s += fmt::format(
        "activations in L3 ({}): L2 cannot hold them with every weight in L3; their layers run "
        "in row bands staged through L2:",
        r.l3_tensors.size());
    for (const std::string& x : r.l3_tensors) s += "\n  " + x;
    s += "\n  layers in bands:";
    for (const LayerReport& l : r.layers)
      if (l.bands > 0) s += fmt::format(" {} ({} bands)", l.name, l.bands);
    s += "\n";
  }
  if (!r.post_nodes.empty()) {
    s += fmt::format("post nodes (default mode {}):\n", r.post_mode);
    for (const PostNodeSummary& n : r.post_nodes)
      s += fmt::format("  {:<17} {}\n", n.kind, n.parameters);
  }
  return s;
}

std::string format_report_json(const Report& r) {
  nlohmann::ordered_json j;
  j["model"] = r.model;
  j["target"] = r.target;
  j["tiler"] = r.tiler;
  j["layers"] = nlohmann::ordered_json::array();
  for (const LayerReport& l : r.layers) {
    j["layers"].push_back({{"name", l.name},
                           {"op", l.op},
                           {"kernel", l.kernel},
                           {"in_shape", l.in_shape},
                           {"out_shape", l.out_shape},
                           {"macs", l.macs},
                           {"tiles", l.tiles},
                           {"tile_shape", l.tile_shape},
                           {"l1_bytes", l.l1_bytes},
                           {"dma_l2_to_l1_bytes", l.dma_l2_to_l1_bytes},
                           {"dma_l1_to_l2_bytes", l.dma_l1_to_l2_bytes},
                           {"dma_l3_to_l2_bytes", l.dma_l3_to_l2_bytes},
                           {"dma_l2_to_l3_bytes", l.dma_l2_to_l3_bytes},
                           {"bands", l.bands},
                           {"compute_cycles", l.compute_cycles},
                           {"dma_cycles", l.dma_cycles},
                           {"l3_cycles", l.l3_cycles},
                           {"cycles", l.cycles},
                           {"bound", l.bound},
                           {"mac_per_cycle", l.mac_per_cycle}});
  }
  const ReportTotals& t = r.total;
  j["total"] = {{"cycles", t.cycles},
                {"macs", t.macs},
                {"mac_per_cycle", t.mac_per_cycle},
                {"latency_ms", t.latency_ms},
                {"fps", t.fps},
                {"cluster_hz", t.cluster_hz},
                {"l1_peak_bytes", t.l1_peak_bytes},
                {"l2_peak_bytes", t.l2_peak_bytes},
                {"l3_bytes", t.l3_bytes},
                {"weight_bytes", t.weight_bytes},
                {"tiles", t.tiles},
                {"compute_cycles", t.compute_cycles},
                {"dma_cycles", t.dma_cycles},
                {"dma_l2_to_l1_bytes", t.dma_l2_to_l1_bytes},
                {"dma_l1_to_l2_bytes", t.dma_l1_to_l2_bytes},
                {"dma_l3_to_l2_bytes", t.dma_l3_to_l2_bytes}};
  j["l3_tensors"] = r.l3_tensors;
  j["calibration"] = r.calibration;
  j["post_mode"] = r.post_mode;
  j["post_nodes"] = nlohmann::ordered_json::array();
  for (const PostNodeSummary& n : r.post_nodes)
    j["post_nodes"].push_back({{"kind", n.kind}, {"parameters", n.parameters}});
  return j.dump(2) + "\n";
}

std::string format_report_csv(const Report& r) {
  std::string s =
      "layer,op,kernel,in_shape,out_shape,macs,tiles,tile_shape,l1_bytes,dma_l2_to_l1_bytes,"
      "dma_l1_to_l2_bytes,dma_l3_to_l2_bytes,compute_cycles,dma_cycles,l3_cycles,cycles,bound,"
      "mac_per_cycle\n";
  for (const LayerReport& l : r.layers) {
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.4f}\n", l.name, l.op,
                     l.kernel, l.in_shape, l.out_shape, l.macs, l.tiles, l.tile_shape, l.l1_bytes,
                     l.dma_l2_to_l1_bytes, l.dma_l1_to_l2_bytes, l.dma_l3_to_l2_bytes,
                     l.compute_cycles, l.dma_cycles, l.l3_cycles, l.cycles, l.bound,
                     l.mac_per_cycle);
  }
  const ReportTotals& t = r.total;
  s += fmt::format("total,,,,,{},{},,{},{},{},{},{},{},,{},,{:.4f}\n", t.macs, t.tiles,
                   t.l1_peak_bytes, t.dma_l2_to_l1_bytes, t.dma_l1_to_l2_bytes,
                   t.dma_l3_to_l2_bytes, t.compute_cycles, t.dma_cycles, t.cycles, t.mac_per_cycle);
  return s;
}

}  // namespace wren::backend
