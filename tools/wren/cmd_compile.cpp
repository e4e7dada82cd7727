// `wren compile MODEL.onnx -o PLAN`: ONNX -> integer graph -> tiled GAP8 plan.
// Prints a one-screen summary (per-layer table of the cycle estimate and the
// L2 memory map with --memory-map); the plan is written atomically.
#include <fmt/core.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "wren/backend/compile.h"
#include "wren/backend/post_nodes.h"
#include "wren/backend/report.h"
#include "wren/backend/target.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"
#include "wren/formats/manifest.h"
#include "wren/frontend/import.h"
#include "wren/frontend/quantize.h"
#include "wren/schema/plan_reader.h"

namespace wren::cli {
namespace {

struct CompileOptions {
  std::string model;
  std::string manifest;
  std::string output;
  std::string target;
  uint32_t l1_budget = 0;
  std::string dialect;
  std::vector<std::string> calibration;
  int pooled_copies = frontend::QuantizeOptions{}.pooled_copies;
  bool memory_map = false;
  bool quiet = false;
};

ir::Graph load_graph(const CompileOptions& o) {
  if (o.dialect == "float" || (o.dialect.empty() && frontend::is_float_onnx(o.model))) {
    frontend::QuantizeOptions q;
    if (o.calibration.empty()) {
      q.calibration.push_back(find_data("data/calibration"));
    } else {
      for (const auto& c : o.calibration) q.calibration.emplace_back(c);
    }
    q.pooled_copies = o.pooled_copies;
    if (!o.quiet) q.progress = frontend::stderr_progress();  // "calibrating 12/49"
    return frontend::quantize_onnx(o.model, q);
  }
  frontend::ImportOptions options;
  if (!o.dialect.empty()) {
    options.dialect = ir::dialect_from_name(o.dialect);
    if (!options.dialect)
      fail(ErrorCode::usage, "--dialect {}: expected nemo, quantlab or float", o.dialect);
  }
  return frontend::import_onnx(o.model, options);
}

void run_compile(CompileOptions o) {
  const auto start = std::chrono::steady_clock::now();
  // A manifest supplies the model (unless given), its dialect and the
  // perception post nodes with their parameters.
  std::optional<formats::ModelManifest> manifest;
  if (!o.manifest.empty()) {
    manifest = formats::load_manifest(o.manifest);
    if (o.model.empty()) o.model = formats::resolve_model_file(*manifest).string();
    if (o.dialect.empty()) o.dialect = std::string(formats::dialect_name(manifest->dialect));
  }
  if (o.model.empty()) fail(ErrorCode::usage, "compile: give MODEL.onnx or --manifest FILE");
  backend::Target target =
      o.target.empty() ? backend::load_default_target() : backend::load_target(o.target);
  if (o.l1_budget != 0) backend::set_l1_budget(target, o.l1_budget);
  const ir::Graph graph = load_graph(o);
  backend::CompileResult result = backend::compile_graph(graph, target);
  if (manifest) {
    perception::PerceptionParams params = manifest->perception;
    // Float models: the output quantum comes from calibration, not the manifest.
    if (!manifest->output_quantum && !graph.outputs.empty()) {
      const ir::Tensor& out = graph.tensors[static_cast<std::size_t>(graph.outputs.front())];
      const double steering = out.scale_of(graph.heads.steering_index);
      const double collision = out.scale_of(graph.heads.collision_index);
      if (steering > 0.0) params.decode.quantum = static_cast<float>(steering);
      if (collision > 0.0 && collision != steering)
        params.decode.collision_quantum = static_cast<float>(collision);
    }
    result.plan_bytes =
        backend::with_post_nodes(result.plan_bytes, params, manifest->fusion_table_file.string());
  }
  backend::write_plan_file(o.output, result.plan_bytes);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (o.quiet) return;
  const LoadedPlan plan = load_plan_bytes(result.plan_bytes, o.output);
  const backend::Report report = backend::make_report(*plan.plan());
  fmt::print("{}", backend::format_report_table(report));
  if (o.memory_map) fmt::print("L2 memory map:\n{}", result.memory_map_text);
  fmt::print("wrote {} ({} bytes) in {:.2f} s\n", o.output, result.plan_bytes.size(), seconds);
}

}  // namespace

void add_compile_command(CLI::App& app) {
  auto opts = std::make_shared<CompileOptions>();
  CLI::App* cmd = app.add_subcommand("compile", "compile an ONNX model into a tiled GAP8 plan");
  cmd->add_option("model", opts->model,
                  "ONNX model (NEMO, Quantlab or float; default: the manifest's)");
  cmd->add_option("--manifest", opts->manifest,
                  "model manifest (models/*.toml): model, dialect, perception post nodes");
  cmd->add_option("-o,--output", opts->output, "plan file to write")->required();
  cmd->add_option("--target", opts->target,
                  "target description (default models/targets/gap8.toml)");
  cmd->add_option("--l1-budget", opts->l1_budget, "L1 bytes for tiles (default: the target's)");
  cmd->add_option("--dialect", opts->dialect, "nemo, quantlab or float (default: detected)");
  cmd->add_option("--calib,--calibration", opts->calibration,
                  "calibration images or folders (float models)");
  cmd->add_option("--pooled-copies", opts->pooled_copies,
                  "int8 copies per channel of the first conv, fused with its max pool: 2 (default) "
                  "= 9 bits, 1 = plain int8, 4 = 10 bits (float models)")
      ->check(CLI::IsMember({1, 2, 4, 8}));
  cmd->add_flag("--memory-map", opts->memory_map, "print the L2 memory map");
  cmd->add_flag("-q,--quiet", opts->quiet, "print nothing on success");
  cmd->callback([opts] { run_compile(*opts); });
}

}  // namespace wren::cli
