#include "wren/runtime/post_process.h"

#include <memory>
#include <string_view>

#include "wren/base/error.h"
#include "wren/perception/parameters.h"

namespace wren::runtime {
namespace {

namespace p = perception;
namespace pp = perception::parameters;

// The single post node of `kind`.
const fb::PostNode& find_node(const fb::Plan& plan, const std::string& source,
                              std::string_view kind) {
  const fb::PostNode* found = nullptr;
  for (const fb::PostNode* node : *plan.post_nodes()) {
    if (node->kind() == nullptr) {
      fail(ErrorCode::invalid_plan, "{}: post node '{}' has no kind", source,
           node->name() ? node->name()->str() : "");
    }
    if (node->kind()->string_view() != kind) continue;
    if (found != nullptr) {
      fail(ErrorCode::invalid_plan, "{}: two '{}' post nodes", source, kind);
    }
    found = node;
  }
  if (found == nullptr) fail(ErrorCode::invalid_plan, "{}: no '{}' post node", source, kind);
  return *found;
}

// Scalar fields equal to 0 are not stored by flatbuffers, so an absent
// scalar reads as 0, which the ranges refuse wherever 0 is meaningless
// (sizes, quantum, σ, range, speeds).
template <typename NodeDesc>
void read_node(const fb::Plan& plan, const std::string& source, const NodeDesc& desc,
               p::PerceptionParams& params) {
  const std::unique_ptr<fb::PostNodeT> node(find_node(plan, source, desc.kind).UnPack());
  const auto& table = desc.plan_get(*node);
  if (table == nullptr) {
    fail(ErrorCode::invalid_plan, "{}: post node '{}' has no {} parameters", source, desc.kind,
         desc.kind);
  }
  auto& s = desc.get(params);
  if (const auto error = pp::from_plan(desc.fields, *table, s)) {
    fail(ErrorCode::invalid_plan, "{}: post node '{}': {}", source, desc.kind, *error);
  }
  if (const auto error = pp::first_out_of_range(desc, s)) {
    fail(ErrorCode::invalid_plan, "{}: post node '{}': {}", source, desc.kind, *error);
  }
}

}  // namespace

bool has_post_nodes(const fb::Plan& plan) {
  return plan.post_nodes() != nullptr && plan.post_nodes()->size() > 0;
}

p::PerceptionParams read_post_nodes(const fb::Plan& plan, const std::string& source) {
  if (!has_post_nodes(plan)) {
    fail(ErrorCode::invalid_plan,
         "{}: the plan has no post-processing nodes (compile it with a manifest)", source);
  }
  p::PerceptionParams params;
  const auto mode = static_cast<std::size_t>(plan.post_mode());
  if (mode >= pp::kMode.values.size()) {
    fail(ErrorCode::invalid_plan, "{}: post_mode {} unknown", source, mode);
  }
  pp::kMode.get(params) = pp::kMode.values[mode];
  pp::for_each_node([&](const auto& desc) { read_node(plan, source, desc, params); });
  try {
    p::validate_perception(params);
  } catch (const Error& e) {
    fail(ErrorCode::invalid_plan, "{}: post nodes: {}", source, e.what());
  }
  return params;
}

ResolvedPerception resolve_perception(const fb::Plan& plan, const BoundPlan& bound,
                                      const std::string& source,
                                      const ManifestPerception* manifest) {
  ResolvedPerception r;
  std::optional<p::PerceptionParams> post;
  if (has_post_nodes(plan)) post = read_post_nodes(plan, source);

  if (manifest != nullptr) {
    r.params = manifest->params;
    r.params_source = manifest->source;
  } else if (post) {
    r.params = *post;
    r.params_source = "plan";
  } else {
    r.params_source = "default";
  }

  p::DecodeParams& d = r.params.decode;
  const std::optional<OutputQuanta> scales = output_quanta(bound);
  if (manifest != nullptr && manifest->has_quantum) {
    d.quantum = manifest->params.decode.quantum;
    d.collision_quantum = manifest->params.decode.collision_quantum;
    r.quantum_source = manifest->source;
  } else if (post) {
    d.quantum = post->decode.quantum;
    d.collision_quantum = post->decode.collision_quantum;
    r.quantum_source = "plan";
  } else if (scales) {
    d.quantum = scales->steering;
    d.collision_quantum = scales->collision;
    r.quantum_source = "plan output scale";
  } else {
    d.quantum = p::kDefaultOutputQuantum;
    d.collision_quantum = 0.0f;
    r.quantum_source = "default";
  }

  if (post) {
    d.steering_index = post->decode.steering_index;
    d.collision_index = post->decode.collision_index;
    d.collision_sigmoid = post->decode.collision_sigmoid;
  } else {
    d.steering_index = bound.steering_index;
    d.collision_index = bound.collision_index;
    d.collision_sigmoid = bound.collision_sigmoid;
  }
  try {
    p::validate_perception(r.params);
  } catch (const Error& e) {
    fail(ErrorCode::invalid_config, "{}: {}", r.params_source, e.what());
  }
  return r;
}

p::PerceptionOutput PostProcess::run(std::span<const int32_t> raw_outputs, const p::ToFFrame* tof,
                                     p::PerceptionMode mode, p::PerceptionState& state) const {
  p::PerceptionParams params = params_;
  params.mode = mode;
  return p::perceive(params, state, decode(raw_outputs), tof);
}

}  // namespace wren::runtime
