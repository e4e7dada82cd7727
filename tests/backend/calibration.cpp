#include "calibration.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "test_graphs.h"
#include "wren/backend/compile.h"
#include "wren/backend/cycle_model.h"
#include "wren/backend/memory_placement.h"
#include "wren/backend/tile_pass.h"
#include "wren/backend/tiler.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"
#include "wren/frontend/import.h"
#include "wren/kernels/select.h"

namespace wren::testing {
namespace {

using backend::Target;

// DORY's runs (gap8-measurements.md §1, §2): FC and cluster at 100 MHz,
// DORY's memory settings, DORY's tiling policy.
constexpr double kDoryHz = 100e6;

constexpr backend::TilerPolicy kDory = backend::TilerPolicy::dory;

Target dory_target(const Target& target) {
  Target t = backend::at_clocks(target, kDoryHz, kDoryHz);
  backend::apply_policy_settings(kDory, t);
  return t;
}

// The best variant's cycles for one convolution with all data in L1 (the
// setting of kernel benchmarks).
double best_conv_cycles(const Target& t, const kernels::Conv2dParams& p, int param_bits) {
  double best = std::numeric_limits<double>::infinity();
  for (kernels::KernelId id : kernels::conv2d_candidates(p, t.cores)) {
    best = std::min(best, backend::conv2d_cycles(t, id, p, false, param_bits));
  }
  return best;
}

kernels::Conv2dParams conv(int in_h, int in_w, int in_c, int out_c, int k, int pad) {
  kernels::Conv2dParams p;
  p.in_h = in_h, p.in_w = in_w, p.in_c = in_c, p.out_c = out_c, p.k_h = p.k_w = k;
  p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = pad;
  p.out_h = in_h + 2 * pad - k + 1, p.out_w = in_w + 2 * pad - k + 1;
  return p;
}

// What DORY's timed region covers (network_template.c at 6d01e9c): each
// layer function, not the L3 -> L2 copy of the next layer's weights (issued
// before the timer starts and waited for after it stops). So a network is
// the sum of its layers under DORY's plan.
double dory_network_cycles(const ir::Graph& g, const Target& target) {
  const Target t = dory_target(target);
  backend::Compilation c;
  c.graph = &g;
  c.target = &t;
  c.tiler = kDory;
  backend::run_backend_passes(c);
  double total = 0;
  for (const backend::LayerTiling& tiling : c.tilings) total += tiling.total_cycles;
  return total;
}

// A layer whose weights exceed what L2 can stage next to its activations
// runs DORY's L3 template: weight tiles of at most half the room, the first
// waited for, each next one streamed while the current one computes.
double l3_tiled_cycles(const ir::Graph& g, int i, const Target& t, double layer_cycles) {
  const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
  const double weight_bytes = backend::param_layout(op).bytes;
  double act_bytes = static_cast<double>(backend::tensor_bytes(g.tensor(op.output)));
  for (int in : op.inputs) act_bytes += static_cast<double>(backend::tensor_bytes(g.tensor(in)));
  const double l2 = static_cast<double>(t.l2_usable_bytes());
  // Activations beyond L2: DORY tiles them from L3 too (read and written once).
  double extra = 0;
  if (act_bytes > l2) {
    backend::Transfer a;
    a.src_level = backend::MemLevel::l3;
    a.dst_level = backend::MemLevel::l2;
    a.inner_bytes = static_cast<uint64_t>(act_bytes);
    extra = backend::transfer_cycles(t.l3_l2, a);
  }
  const double room = std::max(l2 - act_bytes, l2 / 2);
  if (weight_bytes <= room) return layer_cycles + extra;
  const double tiles = std::ceil(weight_bytes / (room / 2));
  backend::Transfer w;
  w.src_level = backend::MemLevel::l3;
  w.dst_level = backend::MemLevel::l2;
  w.inner_bytes = static_cast<uint64_t>(weight_bytes / tiles);
  const double l3 = backend::transfer_cycles(t.l3_l2, w);
  const double per_tile = layer_cycles / tiles;
  return extra + l3 + (tiles - 1) * std::max(per_tile, l3) + per_tile;
}

// Layer by layer under DORY's policy and settings, for graphs whose weights
// the compile-time memory planner cannot stage whole (MobileNets: single
// segments above L2). Returns each layer's cycles, DORY's timed scope.
std::vector<double> compute_dory_layer_cycles(const ir::Graph& g, const Target& target) {
  const Target t = dory_target(target);
  const std::unique_ptr<backend::TilingPolicy> policy = backend::make_tiling_policy(kDory);
  std::vector<double> cycles;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    backend::LayerPlacement placement;
    placement.input_l2_offsets.assign(g.ops[i].inputs.size(), 0);
    const backend::LayerTiling tiling =
        backend::tile_layer(g, static_cast<int>(i), t, placement, *policy);
    cycles.push_back(l3_tiled_cycles(g, static_cast<int>(i), t, tiling.total_cycles));
  }
  return cycles;
}

// Memoised: every MobileNetV1 layer anchor reads the same list.
const std::vector<double>& dory_layer_cycles(const ir::Graph& g, const Target& target) {
  static std::map<std::string, std::vector<double>> memo;
  const std::string key = g.name + "\n" + target.toml_text;
  auto it = memo.find(key);
  if (it == memo.end()) it = memo.emplace(key, compute_dory_layer_cycles(g, target)).first;
  return it->second;
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

// DORY deploys a residual add without a Clip as an 8-bit, saturating add:
// its measured cycles are those of that plan.
ir::Graph onnx_graph(const std::string& model) {
  frontend::ImportOptions options;
  options.saturate_residual_sums = true;
  return frontend::import_onnx(find_data(model), options).graph;
}

// DORY's runs set the BN/ReLU parameter width per network
// (launch_regression_test.sh's --Bn_Relu_Bits at 5084418), whatever the
// ONNX values would allow.
ir::Graph with_param_bits(ir::Graph g, int bits) {
  for (ir::Op& op : g.ops) op.requant_param_bits = bits;
  return g;
}

// MobileNetV1-128 as DORY ran it: 32-bit BN/ReLU parameters (the default of
// DORY's network_generate.py).
const ir::Graph& mobilenet_v1() {
  static const ir::Graph g = with_param_bits(make_mobilenet_v1_graph(128), 32);
  return g;
}

// DORY's names of MobileNetV1's layers -> wren's graph (conv0, dw1, pw1, ...).
int mobilenet_op(const std::string& dory_name) {
  const ir::Graph& g = mobilenet_v1();
  std::string name = dory_name;
  if (dory_name == "conv1") name = "conv0";
  if (dory_name.rfind("pw", 0) == 0)
    name = "pw" + std::to_string(std::stoi(dory_name.substr(2)) - 1);
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    if (g.ops[i].name == name) return static_cast<int>(i);
  }
  fail(ErrorCode::internal, "MobileNetV1 has no layer '{}'", name);
}

using Predictor = std::function<double(const Target&)>;

const std::map<std::string, Predictor>& predictors() {
  static const std::map<std::string, Predictor> table = [] {
    std::map<std::string, Predictor> m;
    m["pulpnn_best_mac_per_cycle"] = [](const Target& t) {
      const auto p = conv(16, 16, 32, 64, 3, 1);
      return static_cast<double>(p.macs()) / best_conv_cycles(t, p, 32);
    };
    // The benchmark's code: one 5x5 filter over a 100x100 input, 100 times.
    const auto conv5x5 = [](int cores) {
      return [cores](const Target& target) {
        Target t = target;
        t.cores = cores;
        return 100 * best_conv_cycles(t, conv(100, 100, 1, 1, 5, 0), 32);
      };
    };
    m["gapsdk_conv5x5_8core_cycles"] = conv5x5(8);
    m["gapsdk_conv5x5_1core_cycles"] = conv5x5(1);
    const auto linear = [](int cores) {
      return [cores](const Target& target) {
        Target t = target;
        t.cores = cores;
        kernels::LinearParams p;
        p.in_features = 1024, p.out_features = 16, p.out_type = kernels::DType::i32;
        return 100 * backend::linear_cycles(t, p, 32);
      };
    };
    m["gapsdk_linear_8core_cycles"] = linear(8);
    m["gapsdk_linear_1core_cycles"] = linear(1);
    m["dory_penguinet64_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/dory-suite/PenguiNet_64/model_int.onnx"), 64), t);
    };
    m["dory_penguinet32_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/dory-suite/PenguiNet_32/model_int.onnx"), 32), t);
    };
    m["dory_smartagri_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/dory-suite/SmartAgri-net/model_int.onnx"), 64), t);
    };
    m["dory_dscnn_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/dory-suite/dscnn_test/model_int.onnx"), 64), t);
    };
    m["dory_tcn_t_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/dory-suite/TCN_T/TCN.onnx"), 64), t);
    };
    // Outside ../shared (data_outside_shared()); DORY ran all of them with
    // 64-bit BN/ReLU parameters.
    for (const char* id :
         {"dory_tcn_test_library_cycles", "dory_residual2_cycles", "dory_dronet_no_pooling_cycles",
          "dory_eegnet_1xw_cycles", "dory_eegnet_hx1_cycles", "dory_eegnetdw_1xw_cycles",
          "dory_eegnetdw_hx1_cycles"}) {
      const std::string model = data_outside_shared(id);
      m[id] = [model](const Target& t) {
        return dory_network_cycles(with_param_bits(onnx_graph(model), 64), t);
      };
    }
    m["dory_residual1_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/dory-suite/Residual_connection_test_1/model_int.onnx"),
                          32),
          t);
    };
    m["dory_dronet_cycles"] = [](const Target& t) {
      return dory_network_cycles(
          with_param_bits(onnx_graph("models/nemo-dronet/model_int.onnx"), 64), t);
    };
    m["dory_mobilenet_v1_cycles"] = [](const Target& t) {
      return sum(dory_layer_cycles(mobilenet_v1(), t));
    };
    m["dory_mobilenet_v2_cycles"] = [](const Target& t) {
      static const ir::Graph g = with_param_bits(make_mobilenet_v2_graph(128), 64);
      return sum(dory_layer_cycles(g, t));
    };
    for (const char* layer :
         {"conv1", "dw1",  "pw2",  "dw2",  "pw3",  "dw3",  "pw4",  "dw4",     "pw5",  "dw5",
          "pw6",   "dw6",  "pw7",  "dw7",  "pw8",  "dw8",  "pw9",  "dw9",     "pw10", "dw10",
          "pw11",  "dw11", "pw12", "dw12", "pw13", "dw13", "pw14", "avgpool", "fc"}) {
      const std::string name = layer;
      m["mnv1_" + name + "_cycles"] = [name](const Target& t) {
        const auto op = static_cast<std::size_t>(mobilenet_op(name));
        return dory_layer_cycles(mobilenet_v1(), t)[op];
      };
    }
    m["dronet_fps"] = [](const Target& t) {
      return t.cluster_hz /
             plan_cycles("models/nemo-dronet/model_int.onnx", t, backend::TilerPolicy::wren);
    };
    return m;
  }();
  return table;
}

}  // namespace

const std::vector<Anchor>& anchors() {
  using enum AnchorRole;
  // Measured values: gap8-measurements.md; DORY's logs (dory_examples
  // network_tested/*.txt at 5084418) for PenguiNet_32, dronet_complete and
  // the networks of ../dory-extra.
  static const std::vector<Anchor> table{
      {"pulpnn_best_mac_per_cycle", fit, 15.5},
      {"gapsdk_linear_1core_cycles", fit, 1465880},
      {"gapsdk_linear_8core_cycles", fit, 223484},
      {"gapsdk_conv5x5_1core_cycles", gap, 17741015},
      {"gapsdk_conv5x5_8core_cycles", gap, 2281309},
      {"mnv1_conv1_cycles", fit, 830000},
      {"mnv1_dw1_cycles", fit, 913000},
      {"mnv1_pw2_cycles", check, 1091000},
      {"mnv1_dw2_cycles", fit, 1016000},
      {"mnv1_pw3_cycles", check, 784000},
      {"mnv1_dw3_cycles", check, 872000},
      {"mnv1_pw4_cycles", check, 1331000},
      {"mnv1_dw4_cycles", check, 462000},
      {"mnv1_pw5_cycles", check, 658000},
      {"mnv1_dw5_cycles", check, 475000},
      {"mnv1_pw6_cycles", check, 1191000},
      {"mnv1_dw6_cycles", check, 256000},
      {"mnv1_pw7_cycles", check, 594000},
      {"mnv1_dw7_cycles", check, 256000},
      {"mnv1_pw8_cycles", check, 1308000},
      {"mnv1_dw8_cycles", check, 256000},
      {"mnv1_pw9_cycles", check, 1308000},
      {"mnv1_dw9_cycles", check, 256000},
      {"mnv1_pw10_cycles", check, 1308000},
      {"mnv1_dw10_cycles", check, 256000},
      {"mnv1_pw11_cycles", check, 1308000},
      {"mnv1_dw11_cycles", check, 256000},
      {"mnv1_pw12_cycles", check, 1308000},
      {"mnv1_dw12_cycles", check, 145000},
      {"mnv1_pw13_cycles", check, 911000},
      {"mnv1_dw13_cycles", fit, 178000},
      {"mnv1_pw14_cycles", check, 2731000},
      {"mnv1_avgpool_cycles", check, 56000},
      {"mnv1_fc_cycles", fit, 1578000},
      {"dory_penguinet64_cycles", fit, 3493610},
      {"dory_penguinet32_cycles", fit, 2912105},
      {"dory_residual1_cycles", fit, 2483003},
      {"dory_smartagri_cycles", check, 3217734},
      {"dory_dscnn_cycles", check, 894814},
      {"dory_tcn_t_cycles", fit, 240111},
      {"dory_tcn_test_library_cycles", check, 2079002},
      {"dory_residual2_cycles", check, 3436930},
      {"dory_dronet_no_pooling_cycles", check, 8844734},
      {"dory_eegnet_1xw_cycles", check, 469339},
      {"dory_eegnet_hx1_cycles", check, 86988},
      {"dory_eegnetdw_1xw_cycles", check, 442030},
      {"dory_eegnetdw_hx1_cycles", check, 87322},
      {"dory_dronet_cycles", check, 7485495},
      {"dory_mobilenet_v1_cycles", check, 21746304},
      {"dory_mobilenet_v2_cycles", check, 24544774},
      {"dronet_fps", bound, 19},
  };
  return table;
}

double predict(const std::string& id, const Target& target) {
  const auto it = predictors().find(id);
  if (it == predictors().end()) fail(ErrorCode::internal, "unknown calibration id '{}'", id);
  return it->second(target);
}

double plan_cycles(const std::string& model, const Target& target, backend::TilerPolicy tiler) {
  const ir::Graph g = onnx_graph(model);
  Target t = target;
  backend::apply_policy_settings(tiler, t);
  backend::Compilation c;
  c.graph = &g;
  c.target = &t;
  c.tiler = tiler;
  backend::run_backend_passes(c);
  double total = 0;
  for (const auto& node : c.plan->nodes) total += static_cast<double>(node->cycles->total);
  return total;
}

std::string network_breakdown(const std::string& model, const Target& target) {
  const ir::Graph g = onnx_graph(model);
  const Target t = dory_target(target);
  backend::Compilation c;
  c.graph = &g;
  c.target = &t;
  c.tiler = kDory;
  backend::run_backend_passes(c);
  std::string s = model + "\n";
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const backend::LayerTiling& l = c.tilings[i];
    const kernels::Conv2dParams* cp = std::get_if<kernels::Conv2dParams>(&g.ops[i].params);
    s += fmt::format(
        "{:<14} {:<22} tiles {:>4} {}x{}x{}/{} db {} compute {:>9.0f} in {:>9.0f} out {:>9.0f} "
        "total {:>9.0f} macs {} bits {} {}\n",
        g.ops[i].name, kernels::kernel_name(l.kernel), l.tiles.size(), l.shape.out_rows,
        l.shape.out_cols, l.shape.out_chs, l.shape.in_chs, l.double_buffered, l.compute_cycles,
        l.dma_in_cycles, l.dma_out_cycles, l.total_cycles, g.ops[i].macs(),
        g.ops[i].requant_param_bits,
        cp ? fmt::format("in {}x{}x{} out {}x{}x{} k{} s{}", cp->in_h, cp->in_w, cp->in_c,
                         cp->out_h, cp->out_w, cp->out_c, cp->k_h, cp->stride_h) +
                 (cp && cp->dilated() ? fmt::format(" k_w {} d {} pad {}/{}", cp->k_w,
                                                    cp->dilation_w, cp->pad_left, cp->pad_right)
                                      : "")
           : "");
  }
  return s;
}

std::string mobilenet_v1_breakdown(const Target& target) {
  const Target t = dory_target(target);
  const ir::Graph& g = mobilenet_v1();
  const std::unique_ptr<backend::TilingPolicy> policy = backend::make_tiling_policy(kDory);
  std::string s =
      network_breakdown("models/nemo-dronet/model_int.onnx", target) +
      network_breakdown("models/dory-suite/PenguiNet_64/model_int.onnx", target) +
      network_breakdown("models/dory-suite/Residual_connection_test_1/model_int.onnx", target) +
      network_breakdown("models/dory-suite/TCN_T/TCN.onnx", target);
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    backend::LayerPlacement placement;
    placement.input_l2_offsets.assign(g.ops[i].inputs.size(), 0);
    const backend::LayerTiling l =
        backend::tile_layer(g, static_cast<int>(i), t, placement, *policy);
    s += fmt::format(
        "{:<8} {:<22} tiles {:>4} {}x{}x{}/{} db {} compute {:>9.0f} in {:>9.0f} out {:>9.0f} "
        "total {:>9.0f} with L3 {:>9.0f}\n",
        g.ops[i].name, kernels::kernel_name(l.kernel), l.tiles.size(), l.shape.out_rows,
        l.shape.out_cols, l.shape.out_chs, l.shape.in_chs, l.double_buffered, l.compute_cycles,
        l.dma_in_cycles, l.dma_out_cycles, l.total_cycles, dory_layer_cycles(g, target)[i]);
  }
  return s;
}

// In dory_examples (60dd66b) but not in ../shared: a copy next to it
// (../dory-extra, same git blobs), present only where it was extracted.
std::string data_outside_shared(const std::string& id) {
  static const std::map<std::string, std::string> models{
      {"dory_tcn_test_library_cycles", "../dory-extra/TCN_test_library/TCN.onnx"},
      {"dory_residual2_cycles", "../dory-extra/Residual_connection_test_2/model_int.onnx"},
      {"dory_dronet_no_pooling_cycles", "../dory-extra/dronet_no_pooling/model_int.onnx"},
      {"dory_eegnet_1xw_cycles", "../dory-extra/eegnet_1d_8b_1xW/eegnet_id_8b.onnx"},
      {"dory_eegnet_hx1_cycles", "../dory-extra/eegnet_1d_8b_Hx1/eegnet_id_8b.onnx"},
      {"dory_eegnetdw_1xw_cycles", "../dory-extra/eegnetDW_1d_8b_1xW/eegnet_id_8b.onnx"},
      {"dory_eegnetdw_hx1_cycles", "../dory-extra/eegnetDW_1d_8b_Hx1/eegnet_id_8b.onnx"},
  };
  const auto it = models.find(id);
  return it == models.end() ? "" : it->second;
}

bool is_network_anchor(const std::string& id) {
  return id.rfind("dory_", 0) == 0;
}

bool is_mobilenet_layer_anchor(const std::string& id) {
  return id.rfind("mnv1_", 0) == 0;
}

}  // namespace wren::testing
