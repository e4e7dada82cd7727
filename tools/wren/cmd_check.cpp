// `wren check MODEL.onnx`: one line per ONNX node saying which wren op it is
// fused into (and its role there), or why it is unsupported. Exits 0 only
// when the whole model lowers.
#include <fmt/core.h>

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "commands.h"
#include "wren/backend/memory_placement.h"
#include "wren/backend/target.h"
#include "wren/base/error.h"
#include "wren/frontend/import.h"
#include "wren/ir/pass.h"

namespace wren::cli {

namespace {

struct CheckOptions {
  std::string model;
  std::string dialect;
  std::string print_after;
};

std::string status_text(const frontend::NodeStatus& s) {
  using Kind = frontend::NodeStatus::Kind;
  switch (s.kind) {
    case Kind::fused:
      return s.wren_op.empty() ? fmt::format("supported: {}", s.detail)
                               : fmt::format("fused into {}: {}", s.wren_op, s.detail);
    case Kind::constant: return fmt::format("supported: {}", s.detail);
    case Kind::head: return fmt::format("head of {}: {}", s.wren_op, s.detail);
    case Kind::unsupported: return fmt::format("UNSUPPORTED: {}", s.detail);
    case Kind::not_reached: return s.detail;
  }
  return {};
}

// On the default target: which activations L2 cannot hold (they live in L3,
// their layers run in row bands), or why the network fits neither.
void print_memory_line(const ir::Graph& g) {
  const backend::Target target = backend::load_default_target();
  try {
    const backend::MemoryPlacement m = backend::place_memory(g, target);
    std::string names;
    int count = 0;
    for (std::size_t t = 0; t < g.tensors.size(); ++t) {
      if (!m.tensor_lives_in_l3(static_cast<int>(t))) continue;
      names += (count++ ? ", " : "") + g.tensors[t].name;
    }
    if (count == 0) return;
    fmt::print(
        "memory: {} activations in L3 on {}: L2's {} usable bytes cannot hold them with every "
        "weight in L3; their layers run in row bands: {}\n",
        count, target.name, target.l2_usable_bytes(), names);
  } catch (const Error& e) {
    if (e.code() != ErrorCode::does_not_fit) throw;
    fmt::print("memory: {}\n", e.what());
  }
}

void run_check(const CheckOptions& o) {
  frontend::ImportOptions options;
  if (!o.dialect.empty()) options.dialect = ir::dialect_from_name(o.dialect);
  const ir::PassHooks hooks = ir::print_after_hooks(o.print_after, frontend::import_pass_names());
  const frontend::CheckReport report = frontend::check_onnx(o.model, options);
  std::size_t width = 4, op_width = 4;
  for (const auto& s : report.nodes) {
    width = std::max(width, s.node.size());
    op_width = std::max(op_width, s.op_type.size());
  }
  int supported = 0;
  std::set<std::string> ops;
  for (std::size_t i = 0; i < report.nodes.size(); ++i) {
    const auto& s = report.nodes[i];
    using Kind = frontend::NodeStatus::Kind;
    if (s.kind == Kind::fused || s.kind == Kind::constant || s.kind == Kind::head) ++supported;
    if (s.kind == Kind::fused && !s.wren_op.empty()) ops.insert(s.wren_op);
    fmt::print("{:>4}  {:<{}}  {:<{}}  {}\n", i, s.node, width, s.op_type, op_width,
               status_text(s));
  }
  fmt::print("{} dialect: {}/{} nodes supported, {} wren ops\n",
             report.dialect ? ir::dialect_name(*report.dialect) : "unknown", supported,
             report.nodes.size(), ops.size());
  if (!report.ok()) throw Error(ErrorCode::invalid_model, report.error);
  // A model check accepts may still need more to import (float models:
  // calibration data); the memory line is then left out.
  std::optional<ir::Graph> graph;
  try {
    graph = frontend::import_onnx(o.model, options, hooks).graph;
  } catch (const Error&) {
    if (hooks.after_pass) throw;
  }
  if (graph) print_memory_line(*graph);
}

}  // namespace

void add_check_command(CLI::App& app) {
  auto opts = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check", "List every ONNX node of a model: the wren op it is fused into, or why not");
  cmd->add_option("model", opts->model, "ONNX model (NEMO or Quantlab integer export)")->required();
  cmd->add_option("--dialect", opts->dialect, "force the dialect instead of detecting it")
      ->check(CLI::IsMember({"nemo", "quantlab"}));
  cmd->add_option("--print-after", opts->print_after,
                  "print the IR's text form after this pass (import, infer-shapes, prune)");
  cmd->callback([opts] { run_check(*opts); });
}

}  // namespace wren::cli
