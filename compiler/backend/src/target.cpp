#include "wren/backend/target.h"

#include <toml++/toml.h>

#include <fstream>
#include <sstream>

#include "wren/base/data_path.h"
#include "wren/base/error.h"

namespace wren::backend {
namespace {

// Reads required keys from one parsed TOML document, naming file and key on error.
class Reader {
 public:
  Reader(const toml::table& root, const std::string& source) : root_(root), source_(source) {}

  double number(std::string_view key, double min_value, bool strictly_greater) const {
    const toml::node_view<const toml::node> node = root_.at_path(key);
    if (!node) fail(ErrorCode::invalid_config, "{}: missing key '{}'", source_, key);
    std::optional<double> value = node.value<double>();
    if (!value || !(node.is_integer() || node.is_floating_point())) {
      fail(ErrorCode::invalid_config, "{}: key '{}' must be a number", source_, key);
    }
    const bool ok = strictly_greater ? *value > min_value : *value >= min_value;
    if (!ok) {
      fail(ErrorCode::invalid_config, "{}: key '{}' = {} must be {} {}", source_, key, *value,
           strictly_greater ? ">" : ">=", min_value);
    }
    return *value;
  }
  double positive(std::string_view key) const { return number(key, 0, true); }
  double non_negative(std::string_view key) const { return number(key, 0, false); }
  // A term later calibrations added: absent, `fallback` (what the model
  // charged before it existed), so older target files keep their plans.
  double non_negative_or(std::string_view key, double fallback) const {
    return root_.at_path(key) ? non_negative(key) : fallback;
  }

  // The range first: converting an out-of-range double is undefined.
  uint32_t bytes(std::string_view key, bool zero_allowed = false) const {
    const double v = zero_allowed ? non_negative(key) : positive(key);
    if (v > 4294967295.0 || v != static_cast<double>(static_cast<uint64_t>(v))) {
      fail(ErrorCode::invalid_config,
           "{}: key '{}' = {} must be a whole number of bytes below 2^32", source_, key, v);
    }
    return static_cast<uint32_t>(v);
  }
  int count(std::string_view key) const {
    const double v = positive(key);
    // The range first: converting an out-of-range double is undefined.
    if (v > 1024 || v != static_cast<double>(static_cast<int>(v))) {
      fail(ErrorCode::invalid_config, "{}: key '{}' = {} must be a whole number in [1, 1024]",
           source_, key, v);
    }
    return static_cast<int>(v);
  }
  std::string text(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) fail(ErrorCode::invalid_config, "{}: missing key '{}'", source_, key);
    auto value = node.value<std::string>();
    if (!value || value->empty()) {
      fail(ErrorCode::invalid_config, "{}: key '{}' must be a non-empty string", source_, key);
    }
    return *value;
  }

 private:
  const toml::table& root_;
  const std::string& source_;
};

DmaCost read_dma(const Reader& r, const std::string& prefix) {
  DmaCost d;
  d.bytes_per_cycle = r.positive(prefix + ".bytes_per_cycle");
  d.setup_cycles = r.non_negative(prefix + ".setup_cycles");
  d.row_cycles = r.non_negative(prefix + ".row_cycles");
  d.command_cycles = r.non_negative_or(prefix + ".command_cycles", 0);
  return d;
}

// HyperRAM costs in cycles of the cluster clock.
DmaCost l3_cost(const Target& t) {
  DmaCost d;
  d.bytes_per_cycle = t.l3_bytes_per_second / t.cluster_hz;
  d.setup_cycles = t.l3_setup_seconds * t.cluster_hz;
  d.row_cycles = t.l3_row_seconds * t.cluster_hz;
  return d;
}

}  // namespace

Target parse_target(const std::string& toml_text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    // {:?} escapes the input excerpt toml++ quotes (it may hold a newline): one line.
    fail(ErrorCode::invalid_config, "{}:{}:{}: {:?}", source, e.source().begin.line,
         e.source().begin.column, e.description());
  }
  const Reader r(root, source);
  Target t;
  t.source = source;
  t.toml_text = toml_text;
  t.name = r.text("target.name");
  t.cores = r.count("cluster.cores");
  t.cluster_hz = r.positive("cluster.frequency_hz");
  t.fc_hz = r.positive("fabric_controller.frequency_hz");
  t.l1_bytes = r.bytes("l1.size_bytes");
  t.l1_stack_core0_bytes = r.bytes("l1.stack_core0_bytes");
  t.l1_stack_other_bytes = r.bytes("l1.stack_other_bytes");
  t.l1_budget_bytes = r.bytes("l1.tile_budget_bytes");
  t.l1_alignment_bytes = r.bytes("l1.alignment_bytes");
  t.l2_bytes = r.bytes("l2.size_bytes");
  t.l2_reserved_bytes = r.bytes("l2.reserved_bytes", true);
  t.l2_alignment_bytes = r.bytes("l2.alignment_bytes");
  t.l3_bytes = r.bytes("l3.size_bytes", true);
  t.l2_l1 = read_dma(r, "dma.l2_l1");

  t.l3_bytes_per_second = r.positive("dma.l3_l2.bytes_per_second");
  t.l3_setup_seconds = r.non_negative("dma.l3_l2.setup_us") * 1e-6;
  t.l3_row_seconds = r.non_negative("dma.l3_l2.row_us") * 1e-6;
  t.l3_l2 = l3_cost(t);
  t.calibration = r.text("calibration.table");

  KernelCost& c = t.cost;
  c.block_step_cycles = r.positive("cost.block_step_cycles");
  c.block_overhead_cycles = r.non_negative("cost.block_overhead_cycles");
  c.leftover_channel_step_cycles = r.positive("cost.leftover_channel_step_cycles");
  c.leftover_channel_overhead_cycles = r.non_negative("cost.leftover_channel_overhead_cycles");
  c.leftover_pixel_step_cycles = r.positive("cost.leftover_pixel_step_cycles");
  c.leftover_pixel_overhead_cycles = r.non_negative("cost.leftover_pixel_overhead_cycles");
  c.k_tail_cycles_per_mac = r.positive("cost.k_tail_cycles_per_mac");
  c.requant32_cycles = r.non_negative("cost.requant32_cycles");
  c.requant64_cycles = r.non_negative("cost.requant64_cycles");
  c.im2col_pixel_cycles = r.non_negative("cost.im2col_pixel_cycles");
  c.im2col_copy_cycles = r.non_negative("cost.im2col_copy_cycles");
  c.conv1d_pixel_cycles = r.non_negative("cost.conv1d_pixel_cycles");
  c.im2col_word_cycles = r.non_negative("cost.im2col_word_cycles");
  c.im2col_byte_cycles = r.non_negative("cost.im2col_byte_cycles");
  c.pointwise_pixel_cycles = r.non_negative("cost.pointwise_pixel_cycles");
  c.psum_cycles_per_output = r.non_negative("cost.psum_cycles_per_output");
  c.depthwise_transpose_cycles_per_byte =
      r.non_negative("cost.depthwise_transpose_cycles_per_byte");
  c.depthwise_channel_cycles = r.non_negative("cost.depthwise_channel_cycles");
  c.depthwise_column_word_cycles = r.non_negative("cost.depthwise_column_word_cycles");
  c.depthwise_step_cycles = r.positive("cost.depthwise_step_cycles");
  c.depthwise_output_cycles = r.non_negative("cost.depthwise_output_cycles");
  c.depthwise_output_store_cycles = r.non_negative("cost.depthwise_output_store_cycles");
  c.pool_cycles_per_window_element = r.positive("cost.pool_cycles_per_window_element");
  c.pool_output_cycles = r.non_negative("cost.pool_output_cycles");
  c.pool_pixel_cycles = r.non_negative_or("cost.pool_pixel_cycles", 0);
  c.pool_leftover_channel_cycles = r.non_negative_or("cost.pool_leftover_channel_cycles", 0);
  c.avgpool_cycles_per_window_element = r.positive("cost.avgpool_cycles_per_window_element");
  c.avgpool_output_cycles = r.non_negative("cost.avgpool_output_cycles");
  c.add_cycles_per_element = r.positive("cost.add_cycles_per_element");
  // Absent: half an element (a clip, a subtraction and a store of its six operations).
  c.add_copy_cycles_per_element =
      r.non_negative_or("cost.add_copy_cycles_per_element", 0.5 * c.add_cycles_per_element);
  c.linear_step_cycles = r.positive("cost.linear_step_cycles");
  c.linear_output_cycles = r.non_negative("cost.linear_output_cycles");
  c.fork_cycles = r.non_negative("cost.fork_cycles");
  c.barrier_cycles = r.non_negative("cost.barrier_cycles");
  c.layer_cycles = r.non_negative("cost.layer_cycles");

  const uint64_t stacks =
      uint64_t{t.l1_stack_core0_bytes} + uint64_t{t.l1_stack_other_bytes} * (t.cores - 1);
  if (uint64_t{t.l1_budget_bytes} + stacks > t.l1_bytes) {
    fail(ErrorCode::invalid_config,
         "{}: key 'l1.tile_budget_bytes' = {} leaves no room for the stacks ({} B of {} B L1)",
         source, t.l1_budget_bytes, stacks, t.l1_bytes);
  }
  if (t.l2_reserved_bytes >= t.l2_bytes) {
    fail(ErrorCode::invalid_config,
         "{}: key 'l2.reserved_bytes' = {} must be below l2.size_bytes = {}", source,
         t.l2_reserved_bytes, t.l2_bytes);
  }
  for (const auto& [key, value] : {std::pair{"l1.alignment_bytes", t.l1_alignment_bytes},
                                   std::pair{"l2.alignment_bytes", t.l2_alignment_bytes}}) {
    if ((value & (value - 1)) != 0) {
      fail(ErrorCode::invalid_config, "{}: key '{}' = {} must be a power of two", source, key,
           value);
    }
  }
  return t;
}

Target load_target(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(ErrorCode::io, "{}: cannot open target description", path.string());
  std::stringstream text;
  text << in.rdbuf();
  return parse_target(text.str(), path.string());
}

Target load_default_target() {
  return load_target(find_own_data("models/targets/gap8.toml"));
}

std::string target_calibration(const std::string& toml_text) {
  try {
    const toml::table root = toml::parse(toml_text);
    return root.at_path("calibration.table").value_or(std::string{});
  } catch (const toml::parse_error&) {
    return {};
  }
}

Target at_clocks(const Target& target, double cluster_hz, double fc_hz) {
  WREN_ASSERT(cluster_hz > 0 && fc_hz > 0);
  Target t = target;
  t.cluster_hz = cluster_hz;
  t.fc_hz = fc_hz;
  t.l3_l2 = l3_cost(t);
  return t;
}

void set_l1_budget(Target& target, uint32_t budget_bytes) {
  const uint64_t stacks = uint64_t{target.l1_stack_core0_bytes} +
                          uint64_t{target.l1_stack_other_bytes} * (target.cores - 1);
  if (budget_bytes == 0 || uint64_t{budget_bytes} + stacks > target.l1_bytes) {
    fail(ErrorCode::usage,
         "target '{}': L1 tile budget {} bytes: must be in [1, {}] (L1 {} B minus {} B of stacks)",
         target.name, budget_bytes, target.l1_bytes - stacks, target.l1_bytes, stacks);
  }
  target.l1_budget_bytes = budget_bytes;
}

}  // namespace wren::backend
