// `wren verify MODEL.onnx --input FILE --golden DIR`: imports the model, runs
// it on the untiled reference executor and compares every layer with DORY's
// golden activations (golden layer i = out_layer{i}.txt = the graph's op i),
// then the final outputs (and a Quantlab `output.txt` when present). Exits 0
// only when everything matches; the last line is `N/N layers bit-exact`.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "wren/base/error.h"
#include "wren/evaluation/golden.h"
#include "wren/evaluation/layer_checks.h"
#include "wren/formats/dory_golden.h"
#include "wren/frontend/import.h"
#include "wren/ir/pass.h"
#include "wren/ir/reference_executor.h"
#include "wren/ir/text.h"

namespace wren::cli {

namespace {

namespace fs = std::filesystem;

struct VerifyOptions {
  std::string model;
  std::string input;
  std::string golden;
  std::string dump;
  std::string dialect;
  std::string print_after;
};

// Compares the network outputs with `output.txt` ([steering raw, sigmoid(collision)]),
// the collision probability at the precision the file stores it with.
bool check_output_file(const fs::path& file, const ir::OutputHeads& heads,
                       const ir::TensorData& out) {
  const formats::GoldenTensor golden = formats::read_dory_golden(file);
  if (golden.values.size() != 2) {
    fail(ErrorCode::invalid_data, "{}: {} values, expected 2 (steering, collision)", file.string(),
         golden.values.size());
  }
  const int32_t steering = out.at(static_cast<std::size_t>(heads.steering_index));
  const int32_t collision = out.at(static_cast<std::size_t>(heads.collision_index));
  const double prob = heads.collision_sigmoid
                          ? 1.0 / (1.0 + std::exp(-static_cast<double>(collision)))
                          : static_cast<double>(collision);
  const int decimals = golden.style == formats::GoldenStyle::integer ? 0 : 3;
  const double stored = std::stod(fmt::format("{:.{}f}", prob, decimals));
  const bool ok = golden.values[0] == steering && golden.values[1] == stored;
  fmt::print(
      "{}: steering {} (expected {}), {}(collision {}) = {:.6g} stored as {} (expected {}): {}\n",
      file.filename().string(), steering, golden.values[0],
      heads.collision_sigmoid ? "sigmoid" : "", collision, prob, stored, golden.values[1],
      ok ? "match" : "MISMATCH");
  return ok;
}

void run_verify(const VerifyOptions& o) {
  const formats::GoldenTensor input_file = formats::read_dory_golden(o.input);
  frontend::ImportOptions options;
  if (!o.dialect.empty()) options.dialect = ir::dialect_from_name(o.dialect);
  options.input_type = evaluation::golden_input_type(input_file);
  const ir::PassHooks hooks = ir::print_after_hooks(o.print_after, frontend::import_pass_names());
  const frontend::ImportedModel model = frontend::import_onnx(o.model, options, hooks);
  const ir::Graph& g = model.graph;
  const ir::TensorData input = evaluation::input_from_golden(input_file, g.tensor(g.input));
  const std::vector<ir::TensorData> stored = ir::run_reference(g, input);
  const fs::path golden_dir = o.golden;
  const std::vector<evaluation::LayerCheck> checks =
      evaluation::check_layers(g, input, stored, golden_dir, o.input);
  std::vector<const evaluation::LayerCheck*> layer_rows;  // the layers' outputs, without stages
  for (const evaluation::LayerCheck& c : checks)
    if (!c.stage) layer_rows.push_back(&c);
  if (!o.dump.empty()) {
    fs::create_directories(o.dump);
    for (const evaluation::LayerCheck* c : layer_rows) {
      formats::write_dory_golden(
          fs::path(o.dump) / fmt::format("out_layer{}.txt", c->layer),
          evaluation::to_golden(c->actual, c->expected.name, c->expected.style));
    }
  }

  fmt::print("{} ({} dialect, {} layers) against {}\n", o.model, ir::dialect_name(g.dialect),
             g.ops.size(), golden_dir.string());
  fmt::print("{:>5}  {:<24} {:<10} {:<16} {:>9} {:>10}  {}\n", "layer", "name", "op", "shape",
             "elements", "mismatches", "first mismatch (h,w,c) expected/actual");
  std::vector<bool> layer_ok(g.ops.size(), true);
  for (const evaluation::LayerCheck& c : checks) {
    const evaluation::LayerComparison& m = c.comparison;
    const std::string first = m.ok() ? "-"
                                     : fmt::format("({},{},{}) {}/{}", m.first_h, m.first_w,
                                                   m.first_c, m.expected, m.actual);
    fmt::print("{:>5}  {:<24} {:<10} {:<16} {:>9} {:>10}  {}\n",
               c.stage ? fmt::format("{}.s", c.layer) : std::to_string(c.layer), c.name, c.op,
               ir::to_text(c.actual.shape), m.elements, m.mismatches, first);
    if (!m.ok()) layer_ok[c.layer] = false;
  }
  const auto exact = std::count(layer_ok.begin(), layer_ok.end(), true);
  bool outputs_ok = true;
  if (!g.outputs.empty() && !g.ops.empty()) {
    const ir::TensorData& out = layer_rows.back()->actual;
    std::vector<int32_t> values;
    for (long long k = 0; k < out.elements(); ++k)
      values.push_back(out.at(static_cast<std::size_t>(k)));
    if (values.size() <= 16) {
      fmt::print("final outputs: [{}] (golden {}: [{}])\n", fmt::join(values, ", "),
                 layer_rows.back()->expected.file.filename().string(),
                 fmt::join(formats::golden_integers(layer_rows.back()->expected), ", "));
    }
    const fs::path output_file = golden_dir / "output.txt";
    if (fs::exists(output_file) && g.ops.back().type == ir::OpType::linear && out.elements() >= 2) {
      outputs_ok = check_output_file(output_file, model.heads, out);
    }
  }
  fmt::print("{}/{} layers bit-exact\n", exact, g.ops.size());
  if (exact != static_cast<int>(g.ops.size()) || !outputs_ok) {
    std::fflush(stdout);
    fail(ErrorCode::mismatch, "{}: {} of {} layers differ from {}{}", o.model,
         g.ops.size() - static_cast<std::size_t>(exact), g.ops.size(), golden_dir.string(),
         outputs_ok ? "" : ", and the final outputs differ from output.txt");
  }
}

}  // namespace

void add_verify_command(CLI::App& app) {
  auto opts = std::make_shared<VerifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify", "Run a model on the reference executor and compare every layer with golden files");
  cmd->add_option("model", opts->model, "ONNX model (NEMO or Quantlab integer export)")->required();
  cmd->add_option("--input", opts->input, "network input in DORY's format (input.txt)")->required();
  cmd->add_option("--golden", opts->golden, "folder with out_layer{i}.txt (and output.txt)")
      ->required();
  cmd->add_option("--dump", opts->dump, "write every layer's output here, in DORY's format");
  cmd->add_option("--dialect", opts->dialect, "force the dialect instead of detecting it")
      ->check(CLI::IsMember({"nemo", "quantlab"}));
  cmd->add_option("--print-after", opts->print_after,
                  "print the IR's text form after this pass (import, infer-shapes, prune)");
  cmd->callback([opts] { run_verify(*opts); });
}

}  // namespace wren::cli
