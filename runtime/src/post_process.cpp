#include "wren/runtime/post_process.h"

#include <string_view>

#include "wren/base/error.h"

namespace wren::runtime {
namespace {

namespace p = perception;

// Finds the single node of `kind` and its params table.
template <typename Table, typename Get>
const Table& node_params(const fb::Plan& plan, const std::string& source, std::string_view kind,
                         Get get) {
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
  const Table* table = get(found);
  if (table == nullptr) {
    fail(ErrorCode::invalid_plan, "{}: post node '{}' has no {} parameters", source, kind, kind);
  }
  return *table;
}

// Scalar fields equal to 0 are not stored by flatbuffers, so an absent
// scalar reads as 0; every parameter whose 0 is meaningless (sizes, quantum,
// σ, range, thresholds, speeds) is then rejected by validate_perception.
// Absent tables and vectors are checked here.

p::CropParams read_crop(const fb::Plan& plan, const std::string& source) {
  const auto& t = node_params<fb::CropParams>(plan, source, "crop",
                                              [](const fb::PostNode* n) { return n->crop(); });
  p::CropParams c;
  c.camera_width = t.camera_width();
  c.camera_height = t.camera_height();
  c.top = t.top();
  c.left = t.left();
  c.width = t.width();
  c.height = t.height();
  return c;
}

p::DecodeParams read_decode(const fb::Plan& plan, const std::string& source) {
  const auto& t = node_params<fb::DecodeParams>(plan, source, "decode",
                                                [](const fb::PostNode* n) { return n->decode(); });
  p::DecodeParams d;
  d.quantum = t.quantum();
  d.steering_index = t.steering_index();
  d.collision_index = t.collision_index();
  d.collision_sigmoid = t.collision_sigmoid();
  d.collision_quantum = t.collision_quantum();
  return d;
}

p::LocalPerceptionParams read_local(const fb::Plan& plan, const std::string& source) {
  const auto& t = node_params<fb::LocalPerceptionParams>(
      plan, source, "local_perception",
      [](const fb::PostNode* n) { return n->local_perception(); });
  p::LocalPerceptionParams l;
  l.sigma = t.sigma();
  l.max_range_mm = t.max_range_mm();
  const auto policy = static_cast<uint8_t>(t.invalid_zones());
  if (policy > static_cast<uint8_t>(fb::InvalidZonePolicy::MAX)) {
    fail(ErrorCode::invalid_plan, "{}: post node 'local_perception': invalid_zones {} unknown",
         source, policy);
  }
  l.invalid_zones = static_cast<p::InvalidZonePolicy>(policy);
  const auto tie = static_cast<uint8_t>(t.tie_break());
  if (tie > static_cast<uint8_t>(fb::ArgmaxTieBreak::MAX)) {
    fail(ErrorCode::invalid_plan, "{}: post node 'local_perception': tie_break {} unknown", source,
         tie);
  }
  l.tie_break = static_cast<p::ArgmaxTieBreak>(tie);
  const auto* kernel = t.kernel_q15();
  if (kernel == nullptr || kernel->size() != l.kernel_q15.size()) {
    fail(ErrorCode::invalid_plan,
         "{}: post node 'local_perception': kernel_q15 has {} weights, expected {} (5x5)", source,
         kernel ? kernel->size() : 0, l.kernel_q15.size());
  }
  for (size_t i = 0; i < l.kernel_q15.size(); ++i) l.kernel_q15[i] = kernel->Get(i);
  return l;
}

p::FusionParams read_fusion(const fb::Plan& plan, const std::string& source) {
  const auto& t = node_params<fb::FusionParams>(plan, source, "fusion",
                                                [](const fb::PostNode* n) { return n->fusion(); });
  p::FusionParams f;
  f.eta = t.eta();
  const auto* cells = t.cells();
  if (cells == nullptr || cells->size() != f.table.agreement.size()) {
    fail(ErrorCode::invalid_plan, "{}: post node 'fusion' has {} table cells, expected 9", source,
         cells ? cells->size() : 0);
  }
  for (size_t i = 0; i < cells->size(); ++i) {
    const fb::FusionCell* cell = cells->Get(i);
    if (cell == nullptr) {
      fail(ErrorCode::invalid_plan, "{}: post node 'fusion': cell {} is missing", source, i);
    }
    f.table.agreement[i] = cell->agreement();
    f.table.yaw_half_steps[i] = cell->yaw_half_steps();
  }
  return f;
}

p::ControlParams read_control(const fb::Plan& plan, const std::string& source) {
  const auto& t = node_params<fb::ControlParams>(
      plan, source, "control", [](const fb::PostNode* n) { return n->control(); });
  const fb::StaircaseParams* s = t.staircase();
  if (s == nullptr) {
    fail(ErrorCode::invalid_plan, "{}: post node 'control' lacks its staircase", source);
  }
  p::ControlParams c;
  c.target_speed_mps = t.target_speed_mps();
  c.max_yaw_rate_dps = t.max_yaw_rate_dps();
  c.target_height_m = t.target_height_m();
  c.staircase.react_mm = s->react_mm();
  c.staircase.slow_mm = s->slow_mm();
  c.staircase.stop_mm = s->stop_mm();
  c.staircase.level_far = s->level_far();
  c.staircase.level_react = s->level_react();
  c.staircase.level_slow = s->level_slow();
  c.staircase.level_stop = s->level_stop();
  return c;
}

p::FilterParams read_filter(const fb::Plan& plan, const std::string& source) {
  const auto& t = node_params<fb::FilterParams>(plan, source, "filter",
                                                [](const fb::PostNode* n) { return n->filter(); });
  p::FilterParams f;
  f.low_pass = t.low_pass();
  f.alpha_forward = t.alpha_forward();
  f.alpha_yaw = t.alpha_yaw();
  f.emergency_brake = t.emergency_brake();
  f.brake_collision = t.brake_collision();
  return f;
}

}  // namespace

p::PerceptionParams read_post_nodes(const fb::Plan& plan, const std::string& source) {
  if (plan.post_nodes() == nullptr || plan.post_nodes()->size() == 0) {
    fail(ErrorCode::invalid_plan,
         "{}: the plan has no post-processing nodes (compile it with a manifest)", source);
  }
  p::PerceptionParams params;
  const auto mode = static_cast<uint8_t>(plan.post_mode());
  if (mode > static_cast<uint8_t>(fb::PerceptionMode::MAX)) {
    fail(ErrorCode::invalid_plan, "{}: post_mode {} unknown", source, mode);
  }
  params.mode = static_cast<p::PerceptionMode>(mode);
  params.crop = read_crop(plan, source);
  params.decode = read_decode(plan, source);
  params.local = read_local(plan, source);
  params.fusion = read_fusion(plan, source);
  params.control = read_control(plan, source);
  params.filter = read_filter(plan, source);
  try {
    p::validate_perception(params);
  } catch (const Error& e) {
    fail(ErrorCode::invalid_plan, "{}: post nodes: {}", source, e.what());
  }
  return params;
}

p::PerceptionOutput PostProcess::run(std::span<const int32_t> raw_outputs, const p::ToFFrame* tof,
                                     p::PerceptionMode mode, p::PerceptionState& state) const {
  p::PerceptionParams params = params_;
  params.mode = mode;
  return p::perceive(params, state, decode(raw_outputs), tof);
}

}  // namespace wren::runtime
