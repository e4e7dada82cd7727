#include "calibration.h"

#include <limits>

#include "test_graphs.h"
#include "wren/backend/compile.h"
#include "wren/backend/cycle_model.h"
#include "wren/backend/report.h"
#include "wren/backend/tiler.h"
#include "wren/base/error.h"
#include "wren/kernels/select.h"
#include "wren/schema/plan_reader.h"

namespace wren::testing {
namespace {

using backend::Target;

// The best variant's cycles for one convolution with all data in L1 (the
// setting of kernel benchmarks).
double best_conv_cycles(const Target& t, const kernels::Conv2dParams& p) {
  double best = std::numeric_limits<double>::infinity();
  for (kernels::KernelId id : kernels::conv2d_candidates(p, t.cores)) {
    best = std::min(best, backend::conv2d_cycles(t, id, p, false));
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

// Per layer tiling and L2<->L1 DMA, plus every layer's weights streamed from
// L3 and overlapped with the previous layer (MobileNet's 4.2 MB of weights
// live in L3; single segments exceed L2, which the compile-time memory
// planner does not split, so the network time is assembled here from the
// same model functions).
double layerwise_network_cycles(const ir::Graph& g, const Target& t) {
  std::vector<double> nodes, l3;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    backend::LayerPlacement placement;
    placement.input_l2_offsets.assign(g.ops[i].inputs.size(), 0);
    const backend::LayerTiling tiling = backend::tile_layer(g, static_cast<int>(i), t, placement);
    nodes.push_back(tiling.total_cycles);
    backend::Transfer w;
    w.src_level = backend::MemLevel::l3;
    w.dst_level = backend::MemLevel::l2;
    w.inner_bytes = backend::param_layout(g.ops[i]).bytes;
    l3.push_back(backend::transfer_cycles(t.l3_l2, w));
  }
  return backend::network_cycles(nodes, l3);
}

}  // namespace

double predict(const std::string& id, const Target& target) {
  if (id == "pulpnn_best_mac_per_cycle") {
    const auto p = conv(16, 16, 32, 64, 3, 1);
    return static_cast<double>(p.macs()) / best_conv_cycles(target, p);
  }
  if (id == "gapsdk_conv5x5_8core_cycles")
    return best_conv_cycles(target, conv(112, 112, 1, 100, 5, 0));
  if (id == "gapsdk_conv5x5_1core_cycles") {
    Target one = target;
    one.cores = 1;
    return best_conv_cycles(one, conv(112, 112, 1, 100, 5, 0));
  }
  if (id == "dronet_fps") {
    const auto result = backend::compile_graph(make_dronet_graph(), target);
    const LoadedPlan plan = load_plan_bytes(result.plan_bytes, "dronet");
    return target.cluster_hz / static_cast<double>(plan->total_cycles());
  }
  if (id == "mobilenet_v1_128_fps") {
    return target.cluster_hz / layerwise_network_cycles(make_mobilenet_v1_graph(128), target);
  }
  fail(ErrorCode::internal, "unknown calibration id '{}'", id);
}

}  // namespace wren::testing
