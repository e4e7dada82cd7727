// The perception chain as plan-resident post-processing nodes: one node per
// step (crop, decode, local_perception, fusion, control, filter), each with
// its parameters in the matching schema table (schema/plan.fbs), plus the
// default mode in Plan.post_mode. The runtime reads them back with
// wren::runtime::PostProcess (runtime/post_process.h), so one plan runs
// global-only, local-only or fused perception.
//
//   bytes = backend::compile_graph(graph, target).plan_bytes;
//   bytes = backend::with_post_nodes(bytes, manifest.perception, table_file);
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "wren/perception/perceive.h"
#include "wren/schema/plan_generated.h"

namespace wren::backend {

// Node kinds, in chain order.
inline constexpr std::string_view kPostCrop = "crop";
inline constexpr std::string_view kPostDecode = "decode";
inline constexpr std::string_view kPostLocalPerception = "local_perception";
inline constexpr std::string_view kPostFusion = "fusion";
inline constexpr std::string_view kPostControl = "control";
inline constexpr std::string_view kPostFilter = "filter";

// Replaces plan.post_nodes with the six nodes for `params` (validated first:
// Error(invalid_config) naming the parameter) and sets plan.post_mode.
// `fusion_table_source` names the fusion table file ("" = built-in default);
// it is recorded for the report only, the cells themselves are stored.
void append_post_nodes(fb::PlanT& plan, const perception::PerceptionParams& params,
                       std::string_view fusion_table_source);

// The same on finished plan bytes (verified, unpacked, repacked).
std::vector<uint8_t> with_post_nodes(std::span<const uint8_t> plan_bytes,
                                     const perception::PerceptionParams& params,
                                     std::string_view fusion_table_source);

// A post node as `wren report` shows it: its kind and its parameters on
// one line. Reads the stored fields as they are (no validation).
struct PostNodeSummary {
  std::string kind;
  std::string parameters;
};
std::vector<PostNodeSummary> summarize_post_nodes(const fb::Plan& plan);

}  // namespace wren::backend
