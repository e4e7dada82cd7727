#include "wren/perception/parameters.h"

#include <fmt/format.h>

#include "wren/base/error.h"

namespace wren::perception::parameters {

std::string Range::text() const {
  const bool has_lo = lo > -kUnbounded;
  const bool has_hi = hi < kUnbounded;
  if (has_lo && has_hi) {
    return fmt::format("in {}{}, {}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
  }
  if (has_lo) return fmt::format("{} {}", lo_open ? ">" : ">=", lo);
  if (has_hi) return fmt::format("{} {}", hi_open ? "<" : "<=", hi);
  return "a number";
}

namespace detail {

void fail_invalid_config(const std::string& message) {
  fail(ErrorCode::invalid_config, "{}", message);
}

std::string out_of_range_message(std::string_view name, const Range& range,
                                 const std::string& value) {
  return fmt::format("{} must be {}, got {}", name, range.text(), value);
}

template <typename Fields, typename Struct>
void collect_differences(const std::string& prefix, const Fields& fields, const Struct& a,
                         const Struct& b, std::vector<std::string>& out) {
  for_each_field(fields, [&](const auto& field) {
    using Field = std::remove_cvref_t<decltype(field)>;
    const std::string name = prefix + std::string(field.name);
    if constexpr (is_group_v<Field>) {
      collect_differences(name + ".", field.fields, field.get(a), field.get(b), out);
    } else if constexpr (is_cells_v<Field>) {
      if (field.get(a).agreement != field.get(b).agreement ||
          field.get(a).yaw_half_steps != field.get(b).yaw_half_steps) {
        out.push_back(name);
      }
    } else {
      if (field.get(a) != field.get(b)) out.push_back(name);
    }
  });
}

}  // namespace detail

std::vector<std::string> differing_fields(const PerceptionParams& a, const PerceptionParams& b,
                                          bool with_quantum) {
  std::vector<std::string> out;
  if (kMode.get(a) != kMode.get(b)) out.emplace_back(kMode.name);
  for_each_node([&](const auto& node) {
    detail::collect_differences(std::string(node.kind) + ".", node.fields, node.get(a), node.get(b),
                                out);
  });
  if (!with_quantum) std::erase(out, std::string("decode.quantum"));
  return out;
}

namespace {

std::string crop_summary(const CropParams& c) {
  return fmt::format("{}x{} camera -> {}x{} at row {}, column {}", c.camera_width, c.camera_height,
                     c.width, c.height, c.top, c.left);
}

std::string decode_summary(const DecodeParams& d) {
  const std::string collision_quantum =
      d.collision_quantum > 0.0f ? fmt::format(" (quantum {})", d.collision_quantum) : "";
  return fmt::format("quantum {}, steering output {} clamped to [-1, 1], collision output {}{}{}",
                     d.quantum, d.steering_index, d.collision_index, collision_quantum,
                     d.collision_sigmoid ? " through a sigmoid" : "");
}

std::string local_summary(const LocalPerceptionParams& l) {
  return fmt::format("sigma {}, max range {} mm, invalid zones {}, ties {}, Q15 kernel [{}]",
                     l.sigma, l.max_range_mm, invalid_zone_policy_name(l.invalid_zones),
                     tie_break_name(l.tie_break), fmt::join(l.kernel_q15, " "));
}

std::string fusion_summary(const FusionParams& f, std::string_view table_source) {
  std::string cells;
  for (std::size_t i = 0; i < f.table.agreement.size(); ++i) {
    cells += fmt::format("{}{}/{:+}", cells.empty() ? "" : " ", f.table.agreement[i],
                         f.table.yaw_half_steps[i]);
  }
  return fmt::format("eta {}, table {} (1_a/yaw half-steps, rows CNN l s r x ToF l s r: {})", f.eta,
                     table_source.empty() ? "default" : table_source, cells);
}

std::string control_summary(const ControlParams& c) {
  const StaircaseParams& s = c.staircase;
  return fmt::format(
      "v_t {} m/s, yaw_t {} deg/s, height {} m, staircase {} >= {} mm, {} >= {} mm, {} >= {} mm, "
      "else {}",
      c.target_speed_mps, c.max_yaw_rate_dps, c.target_height_m, s.level_far, s.react_mm,
      s.level_react, s.slow_mm, s.level_slow, s.stop_mm, s.level_stop);
}

std::string filter_summary(const FilterParams& f) {
  return fmt::format("low-pass {} (alpha forward {}, yaw {}), emergency brake {} (p_col > {})",
                     f.low_pass ? "on" : "off", f.alpha_forward, f.alpha_yaw,
                     f.emergency_brake ? "on" : "off", f.brake_collision);
}

}  // namespace

std::string node_summary(std::string_view kind, const PerceptionParams& p,
                         std::string_view fusion_table_source) {
  if (kind == kCrop.kind) return crop_summary(p.crop);
  if (kind == kDecode.kind) return decode_summary(p.decode);
  if (kind == kLocalPerception.kind) return local_summary(p.local);
  if (kind == kFusion.kind) return fusion_summary(p.fusion, fusion_table_source);
  if (kind == kControl.kind) return control_summary(p.control);
  if (kind == kFilter.kind) return filter_summary(p.filter);
  return "no parameters";
}

}  // namespace wren::perception::parameters
