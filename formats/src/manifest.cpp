#include "wren/formats/manifest.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "wren/base/data_path.h"
#include "wren/base/error.h"

namespace wren::formats {

namespace {

namespace fs = std::filesystem;
using perception::Direction;

std::string read_text(const fs::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(ErrorCode::io, "{}: cannot open {}", path.string(), what);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) fail(ErrorCode::io, "{}: cannot read {}", path.string(), what);
  return ss.str();
}

toml::table parse_toml(std::string_view text, std::string_view origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    // {:?} escapes the input excerpt toml++ quotes (it may hold a newline): one line.
    fail(ErrorCode::invalid_config, "{}:{}:{}: {:?}", origin, e.source().begin.line,
         e.source().begin.column, e.description());
  }
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "floating-point number";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    case toml::node_type::none: break;
  }
  return "value";
}

// Reads the keys of one TOML table, remembering which were used so that
// finish() can reject unknown ones.
class Section {
 public:
  Section(const toml::table* table, std::string name, std::string_view origin)
      : table_(table), name_(std::move(name)), origin_(origin) {}

  bool has(std::string_view key) const { return table_ != nullptr && table_->contains(key); }

  template <typename T>
  void read(std::string_view key, T& value) {
    if (!has(key)) return;
    used_.insert(std::string(key));
    const toml::node& node = *table_->get(key);
    if constexpr (std::is_same_v<T, bool>) {
      if (!node.is_boolean()) wrong_type(key, node, "a boolean");
      value = *node.value<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!node.is_integer()) wrong_type(key, node, "an integer");
      const int64_t v = *node.value<int64_t>();
      if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) {
        fail(ErrorCode::invalid_config, "{}: {}: {} is out of range", origin_, where(key), v);
      }
      value = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!node.is_number()) wrong_type(key, node, "a number");
      value = static_cast<T>(*node.value<double>());
    } else {
      if (!node.is_string()) wrong_type(key, node, "a string");
      value = *node.value<std::string>();
    }
  }

  // Reads a string key and maps it through `parse`; `choices` names the options.
  template <typename E, typename Parse>
  void read_enum(std::string_view key, E& value, Parse parse, std::string_view choices) {
    std::string text;
    if (!has(key)) return;
    read(key, text);
    const auto parsed = parse(text);
    if (!parsed) {
      fail(ErrorCode::invalid_config, "{}: {}: '{}' is not one of {}", origin_, where(key), text,
           choices);
    }
    value = *parsed;
  }

  void require(std::string_view key) const {
    if (!has(key)) fail(ErrorCode::invalid_config, "{}: missing key {}", origin_, where(key));
  }

  void finish() const {
    if (table_ == nullptr) return;
    for (const auto& [key, node] : *table_) {
      if (!used_.contains(std::string(key.str()))) {
        fail(ErrorCode::invalid_config, "{}: unknown key {}", origin_, where(key.str()));
      }
    }
  }

 private:
  std::string where(std::string_view key) const { return fmt::format("'{}.{}'", name_, key); }

  [[noreturn]] void wrong_type(std::string_view key, const toml::node& node,
                               const char* expected) const {
    fail(ErrorCode::invalid_config, "{}:{}: {} must be {}, got a {}", origin_,
         node.source().begin.line, where(key), expected, type_name(node));
  }

  const toml::table* table_;
  std::string name_;
  std::string_view origin_;
  std::set<std::string> used_;
};

const toml::table* section_table(const toml::table& root, std::string_view name,
                                 std::string_view origin) {
  const toml::node* node = root.get(name);
  if (node == nullptr) return nullptr;
  if (!node->is_table()) {
    fail(ErrorCode::invalid_config, "{}:{}: '{}' must be a table ([{}])", origin,
         node->source().begin.line, name, name);
  }
  return node->as_table();
}

std::optional<ModelDialect> parse_dialect(std::string_view name) {
  for (auto d : {ModelDialect::nemo, ModelDialect::quantlab, ModelDialect::float_onnx}) {
    if (name == dialect_name(d)) return d;
  }
  return std::nullopt;
}

std::optional<InputNormalisation> parse_normalisation(std::string_view name) {
  for (auto n : {InputNormalisation::none, InputNormalisation::unit}) {
    if (name == normalisation_name(n)) return n;
  }
  return std::nullopt;
}

}  // namespace

std::string_view dialect_name(ModelDialect dialect) {
  switch (dialect) {
    case ModelDialect::nemo: return "nemo";
    case ModelDialect::quantlab: return "quantlab";
    case ModelDialect::float_onnx: return "float";
  }
  return "unknown";
}

std::string_view normalisation_name(InputNormalisation normalisation) {
  switch (normalisation) {
    case InputNormalisation::none: return "none";
    case InputNormalisation::unit: return "unit";
  }
  return "unknown";
}

ModelManifest parse_manifest(std::string_view text, const fs::path& origin_path) {
  const std::string origin = origin_path.string();
  const toml::table root = parse_toml(text, origin);
  static constexpr std::string_view kSections[] = {
      "model", "input", "outputs", "perception", "local_perception", "fusion", "control", "filter"};
  for (const auto& [key, node] : root) {
    if (std::find(std::begin(kSections), std::end(kSections), key.str()) == std::end(kSections)) {
      fail(ErrorCode::invalid_config, "{}: unknown section [{}]", origin, key.str());
    }
  }
  const auto section = [&](std::string_view name) {
    return Section(section_table(root, name, origin), std::string(name), origin);
  };

  ModelManifest m;
  m.source = origin_path;
  auto& p = m.perception;

  Section model = section("model");
  model.require("file");
  model.require("dialect");
  model.read("file", m.model_file);
  model.read_enum("dialect", m.dialect, parse_dialect, "nemo, quantlab, float");
  model.finish();
  if (m.model_file.empty() || fs::path(m.model_file).is_absolute()) {
    fail(ErrorCode::invalid_config, "{}: 'model.file' must be a path relative to the data root",
         origin);
  }

  Section input = section("input");
  input.read("camera_width", p.crop.camera_width);
  input.read("camera_height", p.crop.camera_height);
  input.read("crop_top", p.crop.top);
  input.read("crop_left", p.crop.left);
  input.read("width", p.crop.width);
  input.read("height", p.crop.height);
  input.read_enum("normalisation", m.normalisation, parse_normalisation, "none, unit");
  input.finish();

  Section outputs = section("outputs");
  if (outputs.has("quantum")) {
    float q = 0.0f;
    outputs.read("quantum", q);
    m.output_quantum = q;
    p.decode.quantum = q;
  } else if (m.dialect != ModelDialect::float_onnx) {
    fail(ErrorCode::invalid_config,
         "{}: missing key 'outputs.quantum' (the {} dialect's ONNX does not carry it)", origin,
         dialect_name(m.dialect));
  }
  outputs.read("steering_index", p.decode.steering_index);
  outputs.read("collision_index", p.decode.collision_index);
  outputs.read("collision_sigmoid", p.decode.collision_sigmoid);
  outputs.read("collision_quantum", p.decode.collision_quantum);
  outputs.finish();

  Section perception_section = section("perception");
  perception_section.read_enum("mode", p.mode, perception::parse_mode, "fused, global, local");
  perception_section.finish();

  Section local = section("local_perception");
  local.read("sigma", p.local.sigma);
  local.read("max_range_mm", p.local.max_range_mm);
  local.read_enum("invalid_zones", p.local.invalid_zones, perception::parse_invalid_zone_policy,
                  "max_range, zero, nearest_valid, as_reported");
  local.read_enum("tie_break", p.local.tie_break, perception::parse_tie_break,
                  "row_major_first, nearest_centre");
  local.finish();

  Section fusion = section("fusion");
  fusion.read("eta", p.fusion.eta);
  if (fusion.has("table")) {
    std::string table;
    fusion.read("table", table);
    m.fusion_table_file = (origin_path.parent_path() / table).lexically_normal();
    p.fusion.table = load_fusion_table(m.fusion_table_file);
  }
  fusion.finish();

  Section control = section("control");
  control.read("target_speed_mps", p.control.target_speed_mps);
  control.read("max_yaw_rate_dps", p.control.max_yaw_rate_dps);
  control.read("target_height_m", p.control.target_height_m);
  control.read("react_mm", p.control.staircase.react_mm);
  control.read("slow_mm", p.control.staircase.slow_mm);
  control.read("stop_mm", p.control.staircase.stop_mm);
  control.read("level_far", p.control.staircase.level_far);
  control.read("level_react", p.control.staircase.level_react);
  control.read("level_slow", p.control.staircase.level_slow);
  control.read("level_stop", p.control.staircase.level_stop);
  control.finish();

  Section filter = section("filter");
  filter.read("low_pass", p.filter.low_pass);
  filter.read("alpha_forward", p.filter.alpha_forward);
  filter.read("alpha_yaw", p.filter.alpha_yaw);
  filter.read("emergency_brake", p.filter.emergency_brake);
  filter.read("brake_collision", p.filter.brake_collision);
  filter.finish();

  try {
    p.local.kernel_q15 = perception::gaussian_kernel_q15(p.local.sigma);
    perception::validate_perception(p);
  } catch (const Error& e) {
    fail(e.code(), "{}: {}", origin, e.what());
  }
  return m;
}

ModelManifest load_manifest(const fs::path& path) {
  return parse_manifest(read_text(path, "model manifest"), path);
}

fs::path resolve_model_file(const ModelManifest& manifest) {
  return find_data(manifest.model_file);
}

perception::FusionTable parse_fusion_table(std::string_view text, std::string_view origin) {
  const toml::table root = parse_toml(text, origin);
  perception::FusionTable table;
  for (const auto& [key, node] : root) {
    if (!perception::parse_direction(key.str())) {
      fail(ErrorCode::invalid_config,
           "{}: unknown section [{}]; expected [left], [straight], [right] (the CNN class)", origin,
           key.str());
    }
  }
  for (int cnn = 0; cnn < perception::kDirections; ++cnn) {
    const auto cnn_name = perception::direction_name(static_cast<Direction>(cnn));
    const toml::table* row = section_table(root, cnn_name, origin);
    if (row == nullptr) {
      fail(ErrorCode::invalid_config, "{}: missing section [{}] (cells cnn={} tof=*)", origin,
           cnn_name, cnn_name);
    }
    for (const auto& [key, node] : *row) {
      if (!perception::parse_direction(key.str())) {
        fail(ErrorCode::invalid_config, "{}: [{}]: unknown ToF class '{}'", origin, cnn_name,
             key.str());
      }
    }
    for (int tof = 0; tof < perception::kDirections; ++tof) {
      const auto tof_name = perception::direction_name(static_cast<Direction>(tof));
      const std::string cell = fmt::format("cell cnn={} tof={}", cnn_name, tof_name);
      const toml::node* cell_node = row->get(tof_name);
      if (cell_node == nullptr) fail(ErrorCode::invalid_config, "{}: missing {}", origin, cell);
      if (!cell_node->is_table()) {
        fail(ErrorCode::invalid_config, "{}:{}: {} must be {{ agreement = 0|1, yaw = ... }}",
             origin, cell_node->source().begin.line, cell);
      }
      Section s(cell_node->as_table(), fmt::format("{}.{}", cnn_name, tof_name), origin);
      s.require("agreement");
      s.require("yaw");
      int64_t agreement = 0;
      double yaw = 0.0;
      s.read("agreement", agreement);
      s.read("yaw", yaw);
      s.finish();
      if (agreement != 0 && agreement != 1) {
        fail(ErrorCode::invalid_config, "{}: {}: agreement {} is not 0 or 1", origin, cell,
             agreement);
      }
      const double half_steps = yaw * 2.0;
      if (!(half_steps >= -2.0 && half_steps <= 2.0) || half_steps != std::round(half_steps)) {
        fail(ErrorCode::invalid_config, "{}: {}: yaw {} is not one of 1, 0.5, 0, -0.5, -1", origin,
             cell, yaw);
      }
      const auto i = static_cast<size_t>(cnn * perception::kDirections + tof);
      table.agreement[i] = static_cast<uint8_t>(agreement);
      table.yaw_half_steps[i] = static_cast<int8_t>(half_steps);
    }
  }
  perception::validate_fusion_table(table, origin);
  return table;
}

perception::FusionTable load_fusion_table(const fs::path& path) {
  return parse_fusion_table(read_text(path, "fusion table"), path.string());
}

}  // namespace wren::formats
