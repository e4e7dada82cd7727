#include "wren/backend/post_nodes.h"

#include <fmt/format.h>

#include <memory>
#include <string>

#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

namespace p = perception;

std::unique_ptr<fb::PostNodeT> make_node(std::string_view kind) {
  auto node = std::make_unique<fb::PostNodeT>();
  node->name = std::string(kind);
  node->kind = std::string(kind);
  return node;
}

std::unique_ptr<fb::CropParamsT> crop_table(const p::CropParams& c) {
  auto t = std::make_unique<fb::CropParamsT>();
  t->camera_width = c.camera_width;
  t->camera_height = c.camera_height;
  t->top = c.top;
  t->left = c.left;
  t->width = c.width;
  t->height = c.height;
  return t;
}

std::unique_ptr<fb::DecodeParamsT> decode_table(const p::DecodeParams& d) {
  auto t = std::make_unique<fb::DecodeParamsT>();
  t->quantum = d.quantum;
  t->steering_index = d.steering_index;
  t->collision_index = d.collision_index;
  t->collision_sigmoid = d.collision_sigmoid;
  t->collision_quantum = d.collision_quantum;
  return t;
}

std::unique_ptr<fb::LocalPerceptionParamsT> local_table(const p::LocalPerceptionParams& l) {
  auto t = std::make_unique<fb::LocalPerceptionParamsT>();
  t->sigma = l.sigma;
  t->max_range_mm = l.max_range_mm;
  t->invalid_zones = static_cast<fb::InvalidZonePolicy>(l.invalid_zones);
  t->tie_break = static_cast<fb::ArgmaxTieBreak>(l.tie_break);
  t->kernel_q15.assign(l.kernel_q15.begin(), l.kernel_q15.end());
  return t;
}

std::unique_ptr<fb::FusionParamsT> fusion_table(const p::FusionParams& f, std::string_view source) {
  auto t = std::make_unique<fb::FusionParamsT>();
  t->eta = f.eta;
  for (size_t i = 0; i < f.table.agreement.size(); ++i) {
    auto cell = std::make_unique<fb::FusionCellT>();
    cell->agreement = f.table.agreement[i];
    cell->yaw_half_steps = f.table.yaw_half_steps[i];
    t->cells.push_back(std::move(cell));
  }
  t->table_source = std::string(source);
  return t;
}

std::unique_ptr<fb::ControlParamsT> control_table(const p::ControlParams& c) {
  auto t = std::make_unique<fb::ControlParamsT>();
  t->target_speed_mps = c.target_speed_mps;
  t->max_yaw_rate_dps = c.max_yaw_rate_dps;
  t->target_height_m = c.target_height_m;
  t->staircase = std::make_unique<fb::StaircaseParamsT>();
  t->staircase->react_mm = c.staircase.react_mm;
  t->staircase->slow_mm = c.staircase.slow_mm;
  t->staircase->stop_mm = c.staircase.stop_mm;
  t->staircase->level_far = c.staircase.level_far;
  t->staircase->level_react = c.staircase.level_react;
  t->staircase->level_slow = c.staircase.level_slow;
  t->staircase->level_stop = c.staircase.level_stop;
  return t;
}

std::unique_ptr<fb::FilterParamsT> filter_table(const p::FilterParams& f) {
  auto t = std::make_unique<fb::FilterParamsT>();
  t->low_pass = f.low_pass;
  t->alpha_forward = f.alpha_forward;
  t->alpha_yaw = f.alpha_yaw;
  t->emergency_brake = f.emergency_brake;
  t->brake_collision = f.brake_collision;
  return t;
}

}  // namespace

void append_post_nodes(fb::PlanT& plan, const p::PerceptionParams& params,
                       std::string_view fusion_table_source) {
  p::validate_perception(params);
  plan.post_nodes.clear();

  auto crop = make_node(kPostCrop);
  crop->outputs = {plan.input};  // writes the network input
  crop->crop = crop_table(params.crop);
  plan.post_nodes.push_back(std::move(crop));

  auto decode = make_node(kPostDecode);
  decode->inputs = plan.outputs;  // reads the network outputs
  decode->decode = decode_table(params.decode);
  plan.post_nodes.push_back(std::move(decode));

  auto local = make_node(kPostLocalPerception);
  local->local_perception = local_table(params.local);
  plan.post_nodes.push_back(std::move(local));

  auto fusion = make_node(kPostFusion);
  fusion->fusion = fusion_table(params.fusion, fusion_table_source);
  plan.post_nodes.push_back(std::move(fusion));

  auto control = make_node(kPostControl);
  control->control = control_table(params.control);
  plan.post_nodes.push_back(std::move(control));

  auto filter = make_node(kPostFilter);
  filter->filter = filter_table(params.filter);
  plan.post_nodes.push_back(std::move(filter));

  plan.post_mode = static_cast<fb::PerceptionMode>(params.mode);
}

std::vector<uint8_t> with_post_nodes(std::span<const uint8_t> plan_bytes,
                                     const p::PerceptionParams& params,
                                     std::string_view fusion_table_source) {
  const fb::Plan* plan = verify_plan(plan_bytes, "compiled plan");
  std::unique_ptr<fb::PlanT> native(plan->UnPack());
  append_post_nodes(*native, params, fusion_table_source);
  return pack_plan(*native);
}

namespace {

std::string describe(const fb::PostNode& n) {
  if (const auto* c = n.crop()) {
    return fmt::format("{}x{} camera -> {}x{} at row {}, column {}", c->camera_width(),
                       c->camera_height(), c->width(), c->height(), c->top(), c->left());
  }
  if (const auto* d = n.decode()) {
    const std::string collision_quantum =
        d->collision_quantum() > 0.0f ? fmt::format(" (quantum {})", d->collision_quantum()) : "";
    return fmt::format("quantum {}, steering output {} clamped to [-1, 1], collision output {}{}{}",
                       d->quantum(), d->steering_index(), d->collision_index(), collision_quantum,
                       d->collision_sigmoid() ? " through a sigmoid" : "");
  }
  if (const auto* l = n.local_perception()) {
    std::string kernel;
    if (l->kernel_q15() != nullptr) {
      for (int32_t w : *l->kernel_q15())
        kernel += fmt::format("{}{}", kernel.empty() ? "" : " ", w);
    }
    return fmt::format("sigma {}, max range {} mm, invalid zones {}, ties {}, Q15 kernel [{}]",
                       l->sigma(), l->max_range_mm(),
                       fb::EnumNameInvalidZonePolicy(l->invalid_zones()),
                       fb::EnumNameArgmaxTieBreak(l->tie_break()), kernel);
  }
  if (const auto* f = n.fusion()) {
    std::string cells;
    if (f->cells() != nullptr) {
      for (const fb::FusionCell* c : *f->cells()) {
        cells +=
            fmt::format("{}{}/{:+}", cells.empty() ? "" : " ", c->agreement(), c->yaw_half_steps());
      }
    }
    const std::string source =
        f->table_source() && f->table_source()->size() ? f->table_source()->str() : "default";
    return fmt::format("eta {}, table {} (1_a/yaw half-steps, rows CNN l s r x ToF l s r: {})",
                       f->eta(), source, cells);
  }
  if (const auto* c = n.control()) {
    const fb::StaircaseParams* s = c->staircase();
    return fmt::format("v_t {} m/s, yaw_t {} deg/s, height {} m, staircase {}",
                       c->target_speed_mps(), c->max_yaw_rate_dps(), c->target_height_m(),
                       s ? fmt::format("{} >= {} mm, {} >= {} mm, {} >= {} mm, else {}",
                                       s->level_far(), s->react_mm(), s->level_react(),
                                       s->slow_mm(), s->level_slow(), s->stop_mm(), s->level_stop())
                         : std::string("missing"));
  }
  if (const auto* f = n.filter()) {
    return fmt::format("low-pass {} (alpha forward {}, yaw {}), emergency brake {} (p_col > {})",
                       f->low_pass() ? "on" : "off", f->alpha_forward(), f->alpha_yaw(),
                       f->emergency_brake() ? "on" : "off", f->brake_collision());
  }
  return "no parameters";
}

}  // namespace

std::vector<PostNodeSummary> summarize_post_nodes(const fb::Plan& plan) {
  std::vector<PostNodeSummary> out;
  if (plan.post_nodes() == nullptr) return out;
  for (const fb::PostNode* n : *plan.post_nodes()) {
    out.push_back({n->kind() ? n->kind()->str() : "?", describe(*n)});
  }
  return out;
}

}  // namespace wren::backend
