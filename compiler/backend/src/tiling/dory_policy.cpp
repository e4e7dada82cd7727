#include "wren/backend/dory_policy.h"

#include <algorithm>

#include "dory_rules.h"
#include "wren/base/error.h"

namespace wren::backend {
namespace {

using kernels::KernelId;

// DORY's ranked tilings tried against wren's L1 layout before falling back.
constexpr std::size_t kDoryTilesTried = 512;

bool has(const TileSpace& space, KernelId id) {
  return std::find(space.kernels.begin(), space.kernels.end(), id) != space.kernels.end();
}

// The PULP-NN kernel DORY's layer template calls, as wren's variant:
// pulp_nn_pointwise_HoWo_parallel for 1x1 stride-1 convolutions but the
// first layer (layer_template.c at 6d01e9c tests `'Relu0' in func_name`
// before the filter size), pulp_nn_conv_Ho_parallel for the others (in 1-D
// networks, run with `--optional 1D_Conv`, pulp_nn_convolution_1D_uint8 and
// its siblings, split over the time axis), pulp_nn_depthwise_generic and
// pulp_nn_linear; pooling and add have one variant each.
KernelId dory_kernel(const TileSpace& space) {
  const LayerFacts& f = space.facts;
  KernelId id = space.kernels.empty() ? KernelId::count : space.kernels.front();
  switch (f.family) {
    case LayerFamily::conv: {
      const bool pointwise = f.k_h == 1 && f.k_w == 1 && f.stride_h == 1 && f.stride_w == 1;
      // The 1-D template has no first-layer rule.
      const bool howo = pointwise && (f.conv1d || !f.first_layer);
      id = howo ? KernelId::conv2d_pointwise_howo : KernelId::conv2d_im2col_ho;
      if (f.conv1d && !pointwise) id = KernelId::conv1d_im2col_wo;
      break;
    }
    case LayerFamily::depthwise: id = KernelId::conv2d_depthwise_co; break;
    case LayerFamily::linear: id = KernelId::linear_co; break;
    default: break;
  }
  if (has(space, id)) return id;
  // Not a variant wren offers for this layer: the im2col one, then its first.
  if (has(space, KernelId::conv2d_im2col_ho)) return KernelId::conv2d_im2col_ho;
  return space.kernels.empty() ? KernelId::count : space.kernels.front();
}

// Whether the layer template overlaps transfers with compute.
bool overlaps_dma(const LayerFacts& f, DoryDma dma) {
  return dma == DoryDma::template_6d01e9c && f.family != LayerFamily::depthwise;
}

int whole_in_chs(const TileSpace& space, int out_chs) {
  return space.in_chs.empty() ? out_chs : space.in_chs.front();
}

TileCandidate candidate(const TileSpace& space, const tiling::DoryTile& t, KernelId kernel,
                        bool double_buffer) {
  return {
      {t.out_rows, t.out_cols, t.out_chs, whole_in_chs(space, t.out_chs)}, kernel, double_buffer};
}

TileCandidate whole_layer(const TileSpace& space, KernelId kernel, bool double_buffer) {
  const int out_chs = space.out_chs.front();
  return {{space.out_rows.front(), space.out_cols.front(), out_chs, whole_in_chs(space, out_chs)},
          kernel,
          double_buffer};
}

// DORY's objective without its rules: the candidate filling L1 most, the
// first of equals; DORY's schedule first, then single buffers.
std::optional<PolicyDecision> largest_occupancy(const TileSpace& space, CandidateEvaluator& eval,
                                                bool double_buffer) {
  for (const bool db : {double_buffer, false}) {
    PolicyDecision best;
    uint32_t best_bytes = 0;
    for (const TileCandidate& c : space.candidates(true, db)) {
      const std::optional<uint32_t> bytes = eval.l1_bytes(c);
      if (!bytes) continue;
      ++best.candidates_tried;
      if (*bytes > best_bytes) {
        best_bytes = *bytes;
        best.chosen = c;
      }
    }
    best.fallback = true;
    if (best.candidates_tried > 0) return best;
  }
  return std::nullopt;
}

}  // namespace

std::optional<PolicyDecision> DoryPolicy::choose(const TileSpace& space,
                                                 CandidateEvaluator& eval) const {
  if (space.out_rows.empty() || space.out_cols.empty() || space.out_chs.empty())
    return std::nullopt;
  const LayerFacts& f = space.facts;
  const bool db = overlaps_dma(f, options_.dma);
  const KernelId kernel = dory_kernel(space);
  const std::optional<tiling::DoryRanking> ranking = tiling::dory_rank(
      f, options_.bn_relu_bits != 0 ? options_.bn_relu_bits : f.requant_param_bits,
      kDoryTilesTried);
  if (ranking) {
    PolicyDecision d;
    const auto try_candidate = [&](const TileCandidate& c) {
      ++d.candidates_tried;
      if (!eval.l1_bytes(c)) return false;
      d.chosen = c;
      return true;
    };
    if (ranking->whole && try_candidate(whole_layer(space, kernel, db))) return d;
    for (const tiling::DoryTile& t : ranking->tiles)
      if (try_candidate(candidate(space, t, kernel, db))) return d;
  }
  return largest_occupancy(space, eval, db);
}

void apply_dory_settings(Target& target, const DorySettings& s) {
  const uint64_t stacks =
      uint64_t{s.stack_core0_bytes} + uint64_t{s.stack_other_bytes} * (target.cores - 1);
  if (uint64_t{s.l1_buffer_bytes} + stacks <= target.l1_bytes) {
    target.l1_stack_core0_bytes = s.stack_core0_bytes;
    target.l1_stack_other_bytes = s.stack_other_bytes;
    target.l1_budget_bytes = s.l1_buffer_bytes;
  }
}

}  // namespace wren::backend
