// Every perception parameter, declared once: for each post node (crop,
// decode, local_perception, fusion, control, filter) its fields with their
// manifest key, valid range, unit and meaning. The manifest reader
// (formats/manifest.h), the plan writer and report (backend/post_nodes.h),
// the plan reader (runtime/post_process.h), validate_perception and the
// tests' equality all walk this table, so a new parameter is one line here,
// its member in the perception struct (which holds the default) and its
// field in schema/plan.fbs.
//
// Naming rule: a field's plan table (schema/plan.fbs, object API *T) has a
// member of the same name as the perception struct's, so one generic
// accessor (WREN_PARAM_MEMBER) reaches both; the compiler checks the rule
// wherever a plan table is read or written. The few fields whose plan form
// differs (the Q15 kernel, the fusion cells, the staircase sub-table) are
// field kinds of their own below. The default mode is not a node field: the
// plan keeps it in Plan.post_mode.
//
//   for_each_node([&](const auto& node) {
//     for_each_field(node.fields, [&](const auto& field) { ... field.get(node.get(params)) ... });
//   });
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "wren/perception/perceive.h"

namespace wren::perception::parameters {

// The member's name and an accessor that works on any struct having it.
// clang-format off
#define WREN_PARAM_MEMBER(member) #member, [](auto& s) -> auto& { return s.member; }
// clang-format on

// A closed, open or half-open interval; NaN is never inside, and neither is
// an infinite value unless a bound is infinite and closed.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  constexpr bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const;  // "in [0, 1)", "> 0", ">= 1"
};

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();
constexpr Range at_least(double lo) {
  return {lo, kUnbounded, false, true};
}
constexpr Range positive() {
  return {0.0, kUnbounded, true, true};
}
constexpr Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
constexpr Range half_open(double lo, double hi) {  // [lo, hi)
  return {lo, hi, false, true};
}
constexpr Range open_closed(double lo, double hi) {  // (lo, hi]
  return {lo, hi, true, false};
}
inline constexpr Range kFlag{};  // booleans: no range

// A number or flag (int32_t, float or bool), the same type in struct and plan.
template <typename Get>
struct Scalar {
  std::string_view name;  // member of the struct and of its plan table
  Get get;
  std::string_view key;  // manifest key in the node's section
  Range range;
  std::string_view unit;
  std::string_view doc;
};
template <typename Get>
constexpr Scalar<Get> scalar(std::string_view name, Get get, std::string_view key, Range range,
                             std::string_view unit, std::string_view doc) {
  return {name, get, key, range, unit, doc};
}

// An enumeration: its name in the manifest, its number (the same in the
// schema's enum) in the plan.
template <typename Get, typename E, std::size_t N>
struct Choice {
  std::string_view name;
  Get get;
  std::string_view key;
  std::array<E, N> values;  // numbered 0..N-1
  std::string_view (*value_name)(E);
  std::string_view doc;

  std::optional<E> parse(std::string_view text) const {
    for (E v : values) {
      if (value_name(v) == text) return v;
    }
    return std::nullopt;
  }
  std::string choices() const {  // "a, b, c"
    std::string s;
    for (E v : values) s += std::string(s.empty() ? "" : ", ") + std::string(value_name(v));
    return s;
  }
};
template <typename Get, typename E, std::size_t N>
constexpr Choice<Get, E, N> choice(std::string_view name, Get get, std::string_view key,
                                   const std::array<E, N>& values,
                                   std::string_view (*value_name)(E), std::string_view doc) {
  return {name, get, key, values, value_name, doc};
}

// A fixed-size integer array, a vector in the plan; not a manifest key: the
// manifest reader derives it from the other fields of the node.
template <typename Get, typename Derive>
struct Array {
  std::string_view name;
  Get get;
  std::string_view element;  // what one value is, for messages: "weights"
  Derive derive;             // node struct -> the array
  std::string_view doc;
};
template <typename Get, typename Derive>
constexpr Array<Get, Derive> array(std::string_view name, Get get, std::string_view element,
                                   Derive derive, std::string_view doc) {
  return {name, get, element, derive, doc};
}

// The fusion table: the manifest key names a table file (read by
// formats::load_fusion_table), the plan stores nine cells
// {agreement, yaw_half_steps}, index cnn * 3 + tof.
struct FusionCells {
  std::string_view name = "table";
  std::string_view key = "table";
  std::string_view plan_name = "cells";
  std::string_view doc = "3x3 table (1_a, yaw half-steps); the manifest names its file";

  static FusionTable& get(FusionParams& f) { return f.table; }
  static const FusionTable& get(const FusionParams& f) { return f.table; }

  template <typename PlanTable>
  static void to_plan(const FusionTable& t, PlanTable& plan) {
    using Cell = typename decltype(plan.cells)::value_type::element_type;
    plan.cells.clear();
    for (std::size_t i = 0; i < t.agreement.size(); ++i) {
      auto cell = std::make_unique<Cell>();
      cell->agreement = t.agreement[i];
      cell->yaw_half_steps = t.yaw_half_steps[i];
      plan.cells.push_back(std::move(cell));
    }
  }
  // The cells as stored; an error message ("cells: 8 table cells, expected 9")
  // when they cannot be a table. Values are checked by validate_fusion_table.
  template <typename PlanTable>
  static std::optional<std::string> from_plan(const PlanTable& plan, FusionTable& t) {
    if (plan.cells.size() != t.agreement.size()) {
      return "cells: " + std::to_string(plan.cells.size()) + " table cells, expected " +
             std::to_string(t.agreement.size());
    }
    for (std::size_t i = 0; i < plan.cells.size(); ++i) {
      if (plan.cells[i] == nullptr) return "table cell " + std::to_string(i) + " missing";
      t.agreement[i] = plan.cells[i]->agreement;
      t.yaw_half_steps[i] = plan.cells[i]->yaw_half_steps;
    }
    return std::nullopt;
  }
};

// A nested struct whose plan form is a sub-table (a pointer in the object
// API); its fields share the node's manifest section.
template <typename Get, typename... Fields>
struct Group {
  std::string_view name;
  Get get;
  std::tuple<Fields...> fields;
};
template <typename Get, typename... Fields>
constexpr Group<Get, Fields...> group(std::string_view name, Get get, Fields... fields) {
  return {name, get, std::tuple<Fields...>(fields...)};
}

// One post node: its kind, which is also its member in the plan's PostNode
// (hence WREN_PARAM_MEMBER), its manifest section, where its struct lives in
// PerceptionParams and its fields.
template <typename PlanGet, typename Get, typename... Fields>
struct Node {
  std::string_view kind;
  PlanGet plan_get;  // PostNode -> the node's params table
  std::string_view section;
  Get get;  // PerceptionParams -> the node's struct
  std::tuple<Fields...> fields;
};
template <typename PlanGet, typename Get, typename... Fields>
constexpr Node<PlanGet, Get, Fields...> node(std::string_view kind, PlanGet plan_get,
                                             std::string_view section, Get get, Fields... fields) {
  return {kind, plan_get, section, get, std::tuple<Fields...>(fields...)};
}

// ---- the description ----

inline constexpr auto kCrop = node(
    WREN_PARAM_MEMBER(crop), "input", [](auto& p) -> auto& { return p.crop; },
    scalar(WREN_PARAM_MEMBER(camera_width), "camera_width", at_least(1), "px",
           "camera frame width"),
    scalar(WREN_PARAM_MEMBER(camera_height), "camera_height", at_least(1), "px",
           "camera frame height"),
    scalar(WREN_PARAM_MEMBER(top), "crop_top", at_least(0), "px", "first camera row copied"),
    scalar(WREN_PARAM_MEMBER(left), "crop_left", at_least(0), "px", "first camera column copied"),
    scalar(WREN_PARAM_MEMBER(width), "width", at_least(1), "px", "network input width"),
    scalar(WREN_PARAM_MEMBER(height), "height", at_least(1), "px", "network input height"));

inline constexpr auto kDecode = node(
    WREN_PARAM_MEMBER(decode), "outputs", [](auto& p) -> auto& { return p.decode; },
    scalar(WREN_PARAM_MEMBER(quantum), "quantum", positive(), "1/LSB",
           "real value of one output LSB (kDefaultOutputQuantum when nothing gives it)"),
    scalar(WREN_PARAM_MEMBER(steering_index), "steering_index", at_least(0), "",
           "position of the steering head in the outputs"),
    scalar(WREN_PARAM_MEMBER(collision_index), "collision_index", at_least(0), "",
           "position of the collision head in the outputs"),
    scalar(WREN_PARAM_MEMBER(collision_sigmoid), "collision_sigmoid", kFlag, "",
           "the collision output is a logit (false: the graph applied the sigmoid)"),
    scalar(WREN_PARAM_MEMBER(collision_quantum), "collision_quantum", at_least(0), "1/LSB",
           "the collision output's own LSB; 0: quantum"));

inline constexpr auto kLocalPerception = node(
    WREN_PARAM_MEMBER(local_perception), "local_perception",
    [](auto& p) -> auto& { return p.local; },
    scalar(WREN_PARAM_MEMBER(sigma), "sigma", open_closed(0, kMaxGaussianSigma), "zones",
           "standard deviation of the 5x5 Gaussian"),
    scalar(WREN_PARAM_MEMBER(max_range_mm), "max_range_mm", closed(1, kMaxRangeLimitMm), "mm",
           "valid zones are clamped to [0, max_range_mm]"),
    choice(WREN_PARAM_MEMBER(invalid_zones), "invalid_zones",
           std::array{InvalidZonePolicy::max_range, InvalidZonePolicy::zero,
                      InvalidZonePolicy::nearest_valid, InvalidZonePolicy::as_reported},
           &invalid_zone_policy_name, "what an invalid zone contributes"),
    choice(WREN_PARAM_MEMBER(tie_break), "tie_break",
           std::array{ArgmaxTieBreak::row_major_first, ArgmaxTieBreak::nearest_centre},
           &tie_break_name, "how equal maxima of the filtered map are resolved"),
    array(
        WREN_PARAM_MEMBER(kernel_q15), "weights",
        [](const LocalPerceptionParams& l) { return gaussian_kernel_q15(l.sigma); },
        "5x5 Q15 Gaussian weights of sigma, row-major, sum 32768"));

inline constexpr auto kFusion = node(
    WREN_PARAM_MEMBER(fusion), "fusion", [](auto& p) -> auto& { return p.fusion; },
    scalar(WREN_PARAM_MEMBER(eta), "eta", half_open(0, 1), "",
           "|θ_CNN| above which the CNN says left or right"),
    FusionCells{});

inline constexpr auto kControl = node(
    WREN_PARAM_MEMBER(control), "control", [](auto& p) -> auto& { return p.control; },
    scalar(WREN_PARAM_MEMBER(target_speed_mps), "target_speed_mps", positive(), "m/s", "v_t"),
    scalar(WREN_PARAM_MEMBER(max_yaw_rate_dps), "max_yaw_rate_dps", positive(), "deg/s", "θ̇_t"),
    scalar(WREN_PARAM_MEMBER(target_height_m), "target_height_m", positive(), "m", "flight height"),
    group(WREN_PARAM_MEMBER(staircase),
          scalar(WREN_PARAM_MEMBER(react_mm), "react_mm", at_least(0), "mm",
                 "d_C from which level_far applies"),
          scalar(WREN_PARAM_MEMBER(slow_mm), "slow_mm", at_least(0), "mm",
                 "d_C from which level_react applies"),
          scalar(WREN_PARAM_MEMBER(stop_mm), "stop_mm", at_least(0), "mm",
                 "d_C from which level_slow applies (below: level_stop)"),
          scalar(WREN_PARAM_MEMBER(level_far), "level_far", closed(0, 1), "", "share of v_t"),
          scalar(WREN_PARAM_MEMBER(level_react), "level_react", closed(0, 1), "", "share of v_t"),
          scalar(WREN_PARAM_MEMBER(level_slow), "level_slow", closed(0, 1), "", "share of v_t"),
          scalar(WREN_PARAM_MEMBER(level_stop), "level_stop", closed(0, 1), "", "share of v_t")));

inline constexpr auto kFilter = node(
    WREN_PARAM_MEMBER(filter), "filter", [](auto& p) -> auto& { return p.filter; },
    scalar(WREN_PARAM_MEMBER(low_pass), "low_pass", kFlag, "", "low-pass the commands"),
    scalar(WREN_PARAM_MEMBER(alpha_forward), "alpha_forward", half_open(0, 1), "",
           "low-pass weight of the previous forward speed"),
    scalar(WREN_PARAM_MEMBER(alpha_yaw), "alpha_yaw", half_open(0, 1), "",
           "low-pass weight of the previous yaw rate"),
    scalar(WREN_PARAM_MEMBER(emergency_brake), "emergency_brake", kFlag, "",
           "stop when p_col exceeds brake_collision"),
    scalar(WREN_PARAM_MEMBER(brake_collision), "brake_collision", closed(0, 1), "",
           "p_col above which the brake stops"));

// The default mode: manifest [perception] mode, plan Plan.post_mode.
inline constexpr std::string_view kModeSection = "perception";
inline constexpr auto kMode =
    choice(WREN_PARAM_MEMBER(mode), "mode",
           std::array{PerceptionMode::fused, PerceptionMode::global, PerceptionMode::local},
           &mode_name, "the perception mode a plan runs by default");

// The nodes in chain order (the order of the plan's post nodes).
inline constexpr auto kNodes =
    std::tuple(kCrop, kDecode, kLocalPerception, kFusion, kControl, kFilter);

// ---- walking the description ----

template <typename Tuple, typename F>
constexpr void for_each_field(const Tuple& fields, F&& f) {
  std::apply([&](const auto&... field) { (f(field), ...); }, fields);
}
template <typename F>
constexpr void for_each_node(F&& f) {
  for_each_field(kNodes, f);
}

template <typename T>
struct IsGroup : std::false_type {};
template <typename Get, typename... Fields>
struct IsGroup<Group<Get, Fields...>> : std::true_type {};
template <typename T>
struct IsChoice : std::false_type {};
template <typename Get, typename E, std::size_t N>
struct IsChoice<Choice<Get, E, N>> : std::true_type {};
template <typename T>
struct IsArray : std::false_type {};
template <typename Get, typename Derive>
struct IsArray<Array<Get, Derive>> : std::true_type {};
template <typename T>
inline constexpr bool is_group_v = IsGroup<std::remove_cvref_t<T>>::value;
template <typename T>
inline constexpr bool is_choice_v = IsChoice<std::remove_cvref_t<T>>::value;
template <typename T>
inline constexpr bool is_array_v = IsArray<std::remove_cvref_t<T>>::value;
template <typename T>
inline constexpr bool is_cells_v = std::is_same_v<std::remove_cvref_t<T>, FusionCells>;

// "{field} must be {range}, got {value}" for the first field of `node`'s
// struct outside its range (flags, choices, arrays and cells have none).
template <typename NodeDesc, typename Struct>
std::optional<std::string> first_out_of_range(const NodeDesc& node, const Struct& s);

// Throws Error(invalid_config) "{node}: " + first_out_of_range's message.
template <typename NodeDesc, typename Struct>
void check_ranges(const NodeDesc& node, const Struct& s);

// Writes the node struct `s` into its plan table `t` (object API).
template <typename Fields, typename Struct, typename Table>
void to_plan(const Fields& fields, const Struct& s, Table& t);

// Reads plan table `t` into `s` as stored (no range checks); returns the
// first structural problem ("kernel_q15 has 24 weights, expected 25",
// "lacks its staircase"), reading what it can.
template <typename Fields, typename Table, typename Struct>
std::optional<std::string> from_plan(const Fields& fields, const Table& t, Struct& s);

// Names ("crop.top", "fusion.table") of the fields that differ between a and
// b, in description order; decode.quantum is left out unless `with_quantum`.
std::vector<std::string> differing_fields(const PerceptionParams& a, const PerceptionParams& b,
                                          bool with_quantum = true);

// One line per node for `wren report` (the stored values as they are).
// `fusion_table_source` is the table file compiled in ("" = "default").
std::string node_summary(std::string_view kind, const PerceptionParams& p,
                         std::string_view fusion_table_source);

// ---- implementation of the templates ----

namespace detail {
[[noreturn]] void fail_invalid_config(const std::string& message);
std::string out_of_range_message(std::string_view name, const Range& range,
                                 const std::string& value);

template <typename Fields, typename Struct>
std::optional<std::string> fields_out_of_range(const Fields& fields, const Struct& s) {
  std::optional<std::string> error;
  for_each_field(fields, [&](const auto& field) {
    using Field = std::remove_cvref_t<decltype(field)>;
    if (error) return;
    if constexpr (is_group_v<Field>) {
      error = detail::fields_out_of_range(field.fields, field.get(s));
    } else if constexpr (!is_choice_v<Field> && !is_array_v<Field> && !is_cells_v<Field>) {
      const auto v = field.get(s);
      if (!field.range.contains(static_cast<double>(v))) {
        error = out_of_range_message(field.name, field.range, fmt::format("{}", v));
      }
    }
  });
  return error;
}
}  // namespace detail

template <typename NodeDesc, typename Struct>
std::optional<std::string> first_out_of_range(const NodeDesc& node, const Struct& s) {
  return detail::fields_out_of_range(node.fields, s);
}

template <typename Fields, typename Struct, typename Table>
void to_plan(const Fields& fields, const Struct& s, Table& t) {
  for_each_field(fields, [&](const auto& field) {
    using Field = std::remove_cvref_t<decltype(field)>;
    if constexpr (is_cells_v<Field>) {
      field.to_plan(field.get(s), t);
    } else {
      auto& out = field.get(t);
      using Out = std::remove_reference_t<decltype(out)>;
      if constexpr (is_group_v<Field>) {
        out = std::make_unique<typename Out::element_type>();
        to_plan(field.fields, field.get(s), *out);
      } else if constexpr (is_array_v<Field>) {
        out.assign(field.get(s).begin(), field.get(s).end());
      } else if constexpr (is_choice_v<Field>) {
        out = static_cast<Out>(static_cast<std::size_t>(field.get(s)));  // same numbering
      } else {
        out = field.get(s);
      }
    }
  });
}

template <typename Fields, typename Table, typename Struct>
std::optional<std::string> from_plan(const Fields& fields, const Table& t, Struct& s) {
  std::optional<std::string> error;
  const auto note = [&](std::optional<std::string> e) {
    if (!error) error = std::move(e);
  };
  for_each_field(fields, [&](const auto& field) {
    using Field = std::remove_cvref_t<decltype(field)>;
    auto& out = field.get(s);
    using Out = std::remove_reference_t<decltype(out)>;
    if constexpr (is_group_v<Field>) {
      if (field.get(t) == nullptr) {
        note("lacks its " + std::string(field.name));
      } else {
        note(from_plan(field.fields, *field.get(t), out));
      }
    } else if constexpr (is_cells_v<Field>) {
      note(field.from_plan(t, out));
    } else if constexpr (is_array_v<Field>) {
      const auto& in = field.get(t);
      if (in.size() != out.size()) {
        note(fmt::format("{} has {} {}, expected {}", field.name, in.size(), field.element,
                         out.size()));
      }
      for (std::size_t i = 0; i < std::min(in.size(), out.size()); ++i) out[i] = in[i];
    } else if constexpr (is_choice_v<Field>) {
      const auto v = static_cast<std::size_t>(field.get(t));
      if (v >= field.values.size()) {
        note(fmt::format("{} {} unknown", field.name, v));
      } else {
        out = field.values[v];
      }
    } else {
      out = static_cast<Out>(field.get(t));
    }
  });
  return error;
}

template <typename NodeDesc, typename Struct>
void check_ranges(const NodeDesc& node, const Struct& s) {
  if (const auto error = first_out_of_range(node, s)) {
    detail::fail_invalid_config(std::string(node.kind) + ": " + *error);
  }
}

}  // namespace wren::perception::parameters
