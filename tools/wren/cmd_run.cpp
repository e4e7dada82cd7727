// `wren run PLAN --input FILE`: executes a compiled plan on the emulated GAP8
// (or in fast mode) and prints the raw int32 outputs and their decoded
// values (steering clamped to [-1, 1], collision probability). The input is
// a grayscale PGM/PNG/JPEG (200x200, or a 324x244 camera frame cropped as
// the manifest says) or a DORY input.txt. `--dump DIR` writes every layer in
// DORY's golden format (out_layer{i}.txt), each file atomically, as the plan
// stores it: a tensor kept as channel copies has every copy as a channel
// (what the emitted code's dumps hold); `--golden` compares summed values.
// The crop, decode and perception parameters come from
// runtime::resolve_perception: --manifest, else the plan's post nodes (wren
// compile --manifest), else the defaults. With parameters from either,
// `--tof FILE --frame K|--time-ms T [--perception fused|global|local]` runs
// the whole chain on that ToF frame.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "exec_cli.h"
#include "wren/base/error.h"
#include "wren/evaluation/golden.h"
#include "wren/evaluation/golden_stages.h"
#include "wren/evaluation/network_input.h"
#include "wren/formats/dory_golden.h"
#include "wren/formats/manifest.h"
#include "wren/perception/decode.h"
#include "wren/runtime/executor.h"
#include "wren/runtime/post_process.h"
#include "wren/schema/plan_reader.h"

namespace wren::cli {
namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string plan;
  std::string input;
  ExecCliOptions exec{.mode = "emulate"};
  std::string dump;
  std::string golden;
  std::string format = "text";
  std::string manifest;
  bool checked = false;
  TofFrameCliOptions tof;
  std::string perception;  // default: the plan's post_mode
};

void dump_layers(const runtime::RunResult& r, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(ErrorCode::io, "{}: cannot create the dump folder: {}", dir.string(), ec.message());
  for (std::size_t i = 0; i < r.layers.size(); ++i) {
    const runtime::LayerOutput& l = r.layers[i];
    const ir::TensorData data = ir::TensorData::from_values({l.h, l.w, l.c}, l.dtype, l.values);
    formats::write_dory_golden(dir / fmt::format("out_layer{}.txt", i),
                               evaluation::to_golden(data, l.name, formats::GoldenStyle::integer));
  }
}

// Every layer of `r` against DORY's golden files in `dir` (the ones for
// `input`); prints one line per differing layer and `N/N layers bit-exact`,
// then fails with ErrorCode::mismatch when any layer or output differs.
void compare_layers(const runtime::BoundPlan& plan, const runtime::RunResult& r,
                    const fs::path& dir, const fs::path& input) {
  std::vector<std::string> names;
  std::vector<bool> has_stage;
  std::map<int, ir::TensorData> value_of;  // tensor id -> a layer's stored output
  for (std::size_t i = 0; i < r.layers.size(); ++i) {
    const runtime::LayerOutput& l = r.layers[i];
    names.push_back(l.name);
    has_stage.push_back(evaluation::has_golden_stage(plan.nodes.at(i).params));
    value_of[plan.nodes[i].output] =
        ir::TensorData::from_values({l.h, l.w, l.c}, l.dtype, l.values);
  }
  const std::vector<evaluation::LayerGoldens> staged =
      evaluation::read_staged_goldens(dir, names, has_stage, input);
  std::vector<formats::GoldenTensor> golden;
  for (const evaluation::LayerGoldens& l : staged) golden.push_back(l.output);
  std::size_t exact = 0;
  const auto report = [](const std::string& what, const evaluation::LayerComparison& c) {
    if (c.ok()) return true;
    fmt::print("layer {}: {} of {} differ, first at ({},{},{}) expected {} actual {}\n", what,
               c.mismatches, c.elements, c.first_h, c.first_w, c.first_c, c.expected, c.actual);
    return false;
  };
  for (std::size_t i = 0; i < r.layers.size(); ++i) {
    const runtime::LayerOutput& l = r.layers[i];
    bool ok = true;
    const runtime::BoundNode& node = plan.nodes[i];
    if (staged[i].stage && value_of.count(node.inputs[0]) && value_of.count(node.inputs[1])) {
      // DORY's file of the sum before the output stage this add fuses.
      const ir::TensorData stage =
          evaluation::add_stage_value(std::get<kernels::AddParams>(node.params),
                                      value_of.at(node.inputs[0]), value_of.at(node.inputs[1]));
      ok = report(fmt::format("{} {} (sum)", i, l.name),
                  evaluation::compare_with_golden(stage, *staged[i].stage));
    }
    const evaluation::LayerComparison c = evaluation::compare_with_golden(
        evaluation::sum_copies(value_of.at(node.output), l.copies), golden[i]);
    ok = report(fmt::format("{} {}", i, l.name), c) && ok;
    if (ok) ++exact;
  }
  const std::vector<int64_t> out = formats::golden_integers(golden.back());
  const bool outputs_ok = std::equal(r.outputs.begin(), r.outputs.end(), out.begin(), out.end());
  fmt::print("{}/{} layers bit-exact\n", exact, r.layers.size());
  if (exact != r.layers.size() || !outputs_ok) {
    std::fflush(stdout);
    fail(ErrorCode::mismatch, "{}: {} of {} layers differ from {}{}", input.string(),
         r.layers.size() - exact, r.layers.size(), dir.string(),
         outputs_ok ? "" : ", and the outputs differ from the last golden file");
  }
}

void run_plan(const RunOptions& o) {
  if (!o.golden.empty() && o.format == "json") {
    fail(ErrorCode::usage, "--golden prints a text comparison: it does not combine with JSON");
  }
  runtime::ExecOptions options = exec_options(o.exec);
  options.checked = o.checked;
  options.keep_layer_outputs = !o.dump.empty() || !o.golden.empty();
  runtime::Executor ex(fs::path(o.plan), options);
  const runtime::BoundPlan& plan = ex.plan();
  // One precedence for run, replay and accuracy (runtime/post_process.h).
  std::optional<runtime::ManifestPerception> manifest;
  if (!o.manifest.empty()) {
    const formats::ModelManifest m = formats::load_manifest(o.manifest);
    manifest = runtime::ManifestPerception{m.perception, m.output_quantum.has_value(), o.manifest};
  }
  const runtime::ResolvedPerception resolved = runtime::resolve_perception(
      *ex.loaded_plan().plan(), plan, o.plan, manifest ? &*manifest : nullptr);
  if (!o.tof.tof.empty() && resolved.params_source == "default") {
    fail(ErrorCode::usage,
         "{}: --tof needs perception parameters: a plan with post nodes (wren compile "
         "--manifest) or --manifest",
         o.plan);
  }
  const perception::DecodeParams& decode = resolved.params.decode;
  std::optional<perception::PerceptionMode> perception_mode;
  if (!o.perception.empty()) {
    perception_mode = perception::parse_mode(o.perception);
    if (!perception_mode) {
      fail(ErrorCode::usage, "--perception {}: expected fused, global or local", o.perception);
    }
  }
  const std::vector<std::byte> input =
      evaluation::read_network_input(o.input, ex.input_tensor(), resolved.params.crop);
  const runtime::RunResult& r = ex.run(input);
  if (!o.dump.empty()) dump_layers(r, o.dump);

  const float collision_lsb =
      decode.collision_quantum > 0.0f ? decode.collision_quantum : decode.quantum;
  const bool decodable = r.outputs.size() >= 2;
  perception::CnnOutputs decoded;
  if (decodable) decoded = perception::decode_outputs(r.outputs, decode);
  std::optional<perception::PerceptionOutput> perceived;
  perception::PerceptionMode used_mode =
      perception_mode.value_or(perception::PerceptionMode::fused);
  if (!o.tof.tof.empty()) {
    const perception::ToFFrame frame = pick_tof_frame(o.tof);
    perception::PerceptionParams params = resolved.params;
    params.mode = used_mode = perception_mode.value_or(resolved.params.mode);
    perception::PerceptionState state;
    perceived =
        perception::perceive(params, state, perception::decode_outputs(r.outputs, decode), &frame);
  }

  if (o.format == "json") {
    nlohmann::json j;
    j["plan"] = o.plan;
    j["model"] = plan.model_name;
    j["mode"] = runtime::exec_mode_name(options.mode);
    j["outputs"] = r.outputs;
    j["quantum"] = decode.quantum;
    j["quantum_source"] = resolved.quantum_source;
    j["collision_quantum"] = collision_lsb;
    if (decodable) {
      j["steering"] = decoded.steering;
      j["collision"] = decoded.collision;
    }
    if (perceived) {
      j["perception_mode"] = perception::mode_name(used_mode);
      j["x_dmax"] = perceived->x_dmax;
      j["x_class"] = perception::direction_name(perceived->x_class);
      j["d_c_mm"] = perceived->d_c_mm;
      j["cnn_class"] = perception::direction_name(perceived->cnn_class);
      j["agreement"] = perceived->agreement;
      j["yaw_rate_dps"] = perceived->yaw_rate_dps;
      j["forward_mps"] = perceived->forward_mps;
    }
    nlohmann::json layers = nlohmann::json::array();
    for (const runtime::LayerCounters& c : r.counters) {
      using runtime::MemLevel;
      layers.push_back({{"name", c.name},
                        {"kernel_calls", c.kernel_calls},
                        {"macs", c.macs},
                        {"dma_l2_to_l1_bytes", c.dma.bytes(MemLevel::l2, MemLevel::l1)},
                        {"dma_l1_to_l2_bytes", c.dma.bytes(MemLevel::l1, MemLevel::l2)},
                        {"dma_l3_to_l2_bytes", c.dma.bytes(MemLevel::l3, MemLevel::l2)},
                        {"dma_transfers", c.dma.total_transfers()}});
    }
    j["layers"] = layers;
    fmt::print("{}\n", j.dump(2));
    return;
  }
  if (o.format != "text") fail(ErrorCode::usage, "--format {}: expected text or json", o.format);
  fmt::print("{}: {} mode", plan.model_name, runtime::exec_mode_name(options.mode));
  if (options.mode == runtime::ExecMode::emulate) fmt::print(", {} cores", ex.options().cores);
  fmt::print("\noutputs: {}\n", fmt::join(r.outputs, " "));
  if (decodable) {
    fmt::print("steering: {:.4f} (raw {} x quantum {})\n", decoded.steering,
               r.outputs[static_cast<std::size_t>(decode.steering_index)], decode.quantum);
    fmt::print("collision probability: {:.4f} (raw {} x quantum {}{})\n", decoded.collision,
               r.outputs[static_cast<std::size_t>(decode.collision_index)], collision_lsb,
               decode.collision_sigmoid ? ", through a sigmoid" : "");
  }
  if (perceived) {
    fmt::print("perception ({}): x_dmax {} ({}), d_C {} mm, CNN {}, agreement {}\n",
               perception::mode_name(used_mode), perceived->x_dmax,
               perception::direction_name(perceived->x_class), perceived->d_c_mm,
               perception::direction_name(perceived->cnn_class), perceived->agreement);
    fmt::print("commands: yaw rate {:.2f} deg/s, forward {:.3f} m/s\n", perceived->yaw_rate_dps,
               perceived->forward_mps);
  }
  if (const std::string note = default_quantum_note(resolved, o.manifest); !note.empty())
    fmt::print("{}\n", note);
  if (!o.dump.empty()) fmt::print("dumped {} layers to {}\n", r.layers.size(), o.dump);
  if (!o.golden.empty()) compare_layers(ex.plan(), r, o.golden, o.input);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* cmd =
      app.add_subcommand("run", "execute a plan on the emulated GAP8 (or in fast mode)");
  cmd->add_option("plan", opts->plan, "plan file (wren compile)")->required();
  cmd->add_option("--input", opts->input, "PGM/PNG/JPEG image or DORY input.txt")->required();
  add_exec_options(cmd, opts->exec,
                   "emulate (default: tiled, DMA, cluster) or fast (host kernels)");
  cmd->add_option(
      "--dump", opts->dump,
      "write every layer in DORY golden format to this folder, as stored (channel copies kept)");
  cmd->add_option("--golden", opts->golden,
                  "folder of DORY golden files: compare every layer and the outputs with them");
  cmd->add_option("--format", opts->format, "text or json");
  cmd->add_option("--manifest", opts->manifest,
                  "model manifest (models/*.toml): crop, quantum and perception parameters, "
                  "instead of the plan's post nodes");
  add_tof_frame_options(cmd, opts->tof, "state_ToF.csv: run the plan's perception post nodes");
  cmd->add_option("--perception", opts->perception,
                  "fused, global or local (default: the plan's mode)");
  cmd->add_flag("--checked", opts->checked, "poison L1 and check guard zones around tile buffers");
  cmd->callback([opts] { run_plan(*opts); });
}

}  // namespace wren::cli
