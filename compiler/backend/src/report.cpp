#include "wren/backend/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "wren/base/atomic_file.h"
#include "wren/base/error.h"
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

}  // namespace

Report make_report(const fb::Plan& plan) {
  Report r;
  r.model = plan.model_name() ? plan.model_name()->str() : "";
  r.target = plan.target() && plan.target()->name() ? plan.target()->name()->str() : "";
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
      if (const fb::NodeCycles* c = node->cycles()) {
        l.compute_cycles = c->compute();
        l.dma_cycles = c->dma_in() + c->dma_out();
        l.l3_cycles = c->l3();
        l.cycles = c->total();
        l.bound = bound_name(c->bound());
      }
      l.mac_per_cycle = l.cycles ? static_cast<double>(l.macs) / static_cast<double>(l.cycles) : 0;
      r.layers.push_back(l);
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
  std::string s = fmt::format("plan of '{}' for target '{}'\n", r.model, r.target);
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

void write_report_plot(const fb::Plan& plan, const Report& r, const std::filesystem::path& png) {
  const int n = static_cast<int>(r.layers.size());
  const int left = 90, right = 30, slot_w = std::max(70, 1200 / std::max(n, 1));
  const int width = left + right + slot_w * std::max(n, 1);
  const int bars_top = 60, bars_h = 300, map_top = bars_top + bars_h + 110, map_h = 420;
  const int height = map_top + map_h + 60;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grey(160, 160, 160), blue(200, 120, 40), orange(40, 140, 240),
      red(60, 60, 200);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const auto text = [&](const std::string& s, int x, int y, double scale, const cv::Scalar& c) {
    cv::putText(img, s, {x, y}, font, scale, c, 1, cv::LINE_AA);
  };
  text(
      fmt::format("{} on {}: {} cycles, {:.2f} MAC/cycle, {:.2f} ms, {:.1f} frame/s", r.model,
                  r.target, r.total.cycles, r.total.mac_per_cycle, r.total.latency_ms, r.total.fps),
      left, 25, 0.6, black);

  // Per-layer bars: compute, DMA (L2<->L1), L3 prefetch.
  uint64_t max_cycles = 1;
  for (const LayerReport& l : r.layers) {
    max_cycles = std::max({max_cycles, l.compute_cycles, l.dma_cycles, l.l3_cycles});
  }
  const int base_y = bars_top + bars_h;
  cv::line(img, {left, base_y}, {width - right, base_y}, black);
  cv::line(img, {left, bars_top}, {left, base_y}, black);
  for (int k = 0; k <= 4; ++k) {
    const int y = base_y - bars_h * k / 4;
    cv::line(img, {left - 4, y}, {left, y}, black);
    text(fmt::format("{:.0f}k", static_cast<double>(max_cycles) * k / 4 / 1e3), 5, y + 4, 0.4,
         black);
    cv::line(img, {left, y}, {width - right, y}, cv::Scalar(235, 235, 235));
  }
  text("cycles per layer", left + 5, bars_top - 8, 0.45, black);
  const int legend_x = width - right - 330;
  cv::rectangle(img, {legend_x, bars_top - 20}, {legend_x + 12, bars_top - 8}, blue, cv::FILLED);
  text("compute", legend_x + 16, bars_top - 9, 0.4, black);
  cv::rectangle(img, {legend_x + 90, bars_top - 20}, {legend_x + 102, bars_top - 8}, orange,
                cv::FILLED);
  text("DMA L2<->L1", legend_x + 106, bars_top - 9, 0.4, black);
  cv::rectangle(img, {legend_x + 210, bars_top - 20}, {legend_x + 222, bars_top - 8}, red,
                cv::FILLED);
  text("L3->L2", legend_x + 226, bars_top - 9, 0.4, black);
  for (int i = 0; i < n; ++i) {
    const LayerReport& l = r.layers[static_cast<std::size_t>(i)];
    const int x0 = left + i * slot_w + slot_w / 8;
    const int bw = std::max(4, slot_w * 3 / 4 / 3);
    const auto bar = [&](int k, uint64_t v, const cv::Scalar& c) {
      const int h =
          static_cast<int>(static_cast<double>(v) / static_cast<double>(max_cycles) * bars_h);
      cv::rectangle(img, {x0 + k * bw, base_y - h}, {x0 + (k + 1) * bw - 1, base_y}, c, cv::FILLED);
    };
    bar(0, l.compute_cycles, blue);
    bar(1, l.dma_cycles, orange);
    bar(2, l.l3_cycles, red);
    text(fmt::format("{}", i), x0, base_y + 16, 0.4, black);
    text(l.name.substr(0, 11), x0 - slot_w / 16, base_y + 32 + (i % 2) * 14, 0.34, black);
    text(fmt::format("{:.1f}", l.mac_per_cycle), x0, base_y + 64, 0.36, grey);
  }
  text("MAC/cycle", 5, base_y + 64, 0.36, grey);

  // L2 memory map: x = node index, y = offset.
  const uint64_t peak = std::max<uint64_t>(plan.l2_peak_bytes(), 1);
  const int map_bottom = map_top + map_h;
  text(fmt::format(
           "L2 memory map (peak {} B of {} B usable); x: layer, y: offset", plan.l2_peak_bytes(),
           plan.target() ? plan.target()->l2_bytes() - plan.target()->l2_reserved_bytes() : 0),
       left + 5, map_top - 12, 0.45, black);
  cv::rectangle(img, {left, map_top}, {width - right, map_bottom}, grey);
  for (int k = 0; k <= 4; ++k) {
    const int y = map_bottom - map_h * k / 4;
    text(fmt::format("{:.0f} KiB", static_cast<double>(peak) * k / 4 / 1024), 5, y + 4, 0.4, black);
  }
  // Activations are labelled by the layer producing them (tensor names are often ONNX ids).
  std::map<std::string, std::string> producer;
  if (plan.nodes() && plan.tensors()) {
    for (const fb::Node* node : *plan.nodes()) {
      const auto id = static_cast<flatbuffers::uoffset_t>(node->output());
      if (id < plan.tensors()->size() && plan.tensors()->Get(id)->name() && node->name()) {
        producer[plan.tensors()->Get(id)->name()->str()] = node->name()->str() + " out";
      }
    }
    const auto in = static_cast<flatbuffers::uoffset_t>(plan.input());
    if (in < plan.tensors()->size() && plan.tensors()->Get(in)->name()) {
      producer[plan.tensors()->Get(in)->name()->str()] = "network input";
    }
  }
  if (plan.memory_map()) {
    for (const fb::MemoryRegion* m : *plan.memory_map()) {
      if (m->level() != fb::MemLevel::l2) continue;
      const int first = std::max(0, m->first_use());
      const int last = std::min(n - 1, m->last_use());
      const int x0 = left + first * slot_w + 1, x1 = left + (last + 1) * slot_w - 1;
      const int y1 = map_bottom - static_cast<int>(static_cast<double>(m->offset()) / peak * map_h);
      const int y0 = map_bottom -
                     static_cast<int>(static_cast<double>(m->offset() + m->bytes()) / peak * map_h);
      const cv::Scalar fill = m->kind() == fb::RegionKind::activation ? cv::Scalar(230, 200, 150)
                              : m->kind() == fb::RegionKind::weights  ? cv::Scalar(150, 220, 150)
                                                                      : cv::Scalar(150, 170, 240);
      cv::rectangle(img, {x0, y0}, {x1, y1}, fill, cv::FILLED);
      cv::rectangle(img, {x0, y0}, {x1, y1}, grey);
      if (y1 - y0 >= 12 && m->name()) {
        std::string label = m->name()->str();
        if (m->kind() == fb::RegionKind::activation && producer.count(label))
          label = producer[label];
        label = fmt::format("{} {}K", label, (m->bytes() + 1023) / 1024);
        text(label.substr(0, static_cast<std::size_t>(std::max(4, (x1 - x0) / 7))), x0 + 3,
             (y0 + y1) / 2 + 4, 0.34, black);
      }
    }
  }
  for (int i = 0; i < n; ++i)
    text(fmt::format("{}", i), left + i * slot_w + slot_w / 2 - 4, map_bottom + 16, 0.4, black);
  const int ly = map_bottom + 40;
  cv::rectangle(img, {left, ly - 10}, {left + 12, ly + 2}, cv::Scalar(230, 200, 150), cv::FILLED);
  text("activation", left + 16, ly, 0.4, black);
  cv::rectangle(img, {left + 110, ly - 10}, {left + 122, ly + 2}, cv::Scalar(150, 220, 150),
                cv::FILLED);
  text("weights (resident)", left + 126, ly, 0.4, black);
  cv::rectangle(img, {left + 280, ly - 10}, {left + 292, ly + 2}, cv::Scalar(150, 170, 240),
                cv::FILLED);
  text("weights staged from L3", left + 296, ly, 0.4, black);

  std::vector<uchar> encoded;
  if (!cv::imencode(".png", img, encoded))
    fail(ErrorCode::io, "{}: PNG encoding failed", png.string());
  write_file_atomic(png, std::span<const std::byte>(
                             reinterpret_cast<const std::byte*>(encoded.data()), encoded.size()));
}

}  // namespace wren::backend
