// The emitted application against the runtime: for NEMO PULP-Dronet and
// Quantlab Dronet v3 at the default L1 budget and at 16000 B, DORY's TCN_T,
// Residual_connection_test_1 at 16000 B (a K-tiled FC) and at 40000 B of L2 (activations in L3,
// layers in row bands), and the NEMO plan with its post nodes on a camera and a ToF frame (and,
// host only, three more DORY-suite networks), `wren emit`, then the host build (threads) and the
// rv32 build under QEMU (8 harts) must print the runtime's outputs and every layer's output (the
// runtime's emulate mode is what `wren run --dump` writes): element by element on the host
// (DUMP=1), as a 64-bit FNV-1a hash of the values under QEMU (DUMP=hash: its UART needs ~15 s for
// all values); and the text from "outputs:" on (decode, perception, commands, notes) must be `wren
// run`'s. Each build folder is kept between runs: only changed files are copied in, so make
// rebuilds only what changed.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "emit_support.h"
#include "wren/base/data_path.h"
#include "wren/evaluation/network_input.h"
#include "wren/runtime/executor.h"
#include "wren/runtime/post_process.h"
#include "wren/schema/plan_reader.h"

namespace wren::emit_test {
namespace {

struct Case {
  const char* name;
  const char* folder;  // under models/ of the data
  const char* onnx;
  uint32_t l1_budget_bytes;  // 0: the target's default
  // Instead of the ONNX: a manifest of the repository's models/ (the plan
  // then has post nodes), compiled with `compile_args`.
  const char* manifest = "";
  const char* compile_args = "";
  const char* input = "";  // a data file; default: the folder's input.txt
  const char* tof = "";    // a flight's state_ToF.csv and --time-ms (the post nodes)
  int64_t tof_time_ms = 0;
  const char* perception = "";  // --perception; default: the plan's mode
  // Nonzero: compiled for GAP8 with this much L2 and none reserved, so that
  // activations live in L3 and layers run in row bands (docs/l3-activations.md).
  uint32_t l2_bytes = 0;
};

struct Build {
  const char* name;
  const char* tool;  // the compiler or emulator it needs besides make and cc
  const char* make_target;
  const char* dump;  // DUMP=: 1 (every value) or hash (the QEMU UART is slow)
  const char* run;   // empty: the make target runs it
};

// Names for gtest's listings (ctest shows them).
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}
void PrintTo(const Build& b, std::ostream* os) {
  *os << b.name;
}

constexpr const char* kFlight = "data/flights/O0";

// Built for the host and for rv32 under QEMU: one per model class.
const Case kCases[] = {
    {"nemo_default", "nemo-dronet", "model_int.onnx", 0},
    {"nemo_b16000", "nemo-dronet", "model_int.onnx", 16000},
    {"quantlab_default", "quantlab-dronet-v3", "DRONETV3_ql_integerized.onnx", 0},
    {"quantlab_b16000", "quantlab-dronet-v3", "DRONETV3_ql_integerized.onnx", 16000},
    // 1-D input, dilated convolutions, residual adds with a rescale (sum_shift).
    {"tcn_default", "dory-suite/TCN_T", "TCN.onnx", 0},
    // A 10000-feature FC in input-feature tiles: int32 partial sums in L1.
    {"residual1_b16000", "dory-suite/Residual_connection_test_1", "model_int.onnx", 16000},
    // The post nodes on a camera frame and its ToF frame (decode's sigmoid
    // through wren_exp.h; EmitPost.DecodeUnderQemu* sweeps its raws).
    {.name = "nemo_post",
     .folder = "nemo-dronet",
     .onnx = "",
     .l1_budget_bytes = 0,
     .manifest = "models/nemo-dronet.toml",
     .input = "data/flights/O0/images/71380.jpeg",
     .tof = "state_ToF.csv",
     .tof_time_ms = 71380,
     .perception = "global"},
    // Activations in L3 at 40000 B of L2: the input and early maps in L3, 33
    // row bands (L3 -> L2 loads, L2 -> L3 stores), the residual add in bands.
    {.name = "residual1_l2_40000",
     .folder = "dory-suite/Residual_connection_test_1",
     .onnx = "model_int.onnx",
     .l1_budget_bytes = 0,
     .l2_bytes = 40000},
};

// Host builds only (QEMU runs are slower): the other classes.
const Case kHostCases[] = {
    // Depthwise convolutions, average pooling.
    {"dscnn_default", "dory-suite/dscnn_test", "model_int.onnx", 0},
    // Hidden FC layers, CHW goldens.
    {"smartagri_b8000", "dory-suite/SmartAgri-net", "model_int.onnx", 8000},
    {"penguinet32_default", "dory-suite/PenguiNet_32", "model_int.onnx", 0},
    // The float PULP-Dronet v2 (PTQ, compile ~15 s with calibration) is
    // checked outside the tests (emitter/README.md).
};

constexpr Build kBuilds[] = {
    {"host", "cc", "build-host", "1", "build/host/app-dump"},
    {"rv32", "qemu-system-riscv32", "run-rv32", "hash", ""},
};

// Copies the files of `from` whose bytes differ into `to` (mtimes of the
// others stay, so make keeps their objects).
void sync_tree(const fs::path& from, const fs::path& to) {
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(from)) {
    if (!e.is_regular_file()) continue;
    const fs::path dst = to / fs::relative(e.path(), from);
    fs::create_directories(dst.parent_path());
    if (fs::exists(dst) && read_text(dst) == read_text(e.path())) continue;
    fs::copy_file(e.path(), dst, fs::copy_options::overwrite_existing);
  }
}

// Sets `key = value` on its line after `section` (false when it is missing).
bool replace_in_section(std::string& toml, const std::string& section, const std::string& key,
                        const std::string& value) {
  const std::size_t at = toml.find(section + "\n");
  if (at == std::string::npos) return false;
  const std::size_t line = toml.find("\n" + key + " = ", at);
  if (line == std::string::npos) return false;
  const std::size_t end = toml.find('\n', line + 1);
  toml.replace(line + 1, end - line - 1, key + " = " + value);
  return true;
}

std::vector<int64_t> parse_values(std::istringstream& in) {
  std::vector<int64_t> v;
  int64_t x;
  while (in >> x) v.push_back(x);
  return v;
}

struct AppOutput {
  std::vector<int64_t> outputs;
  std::map<int, std::vector<int64_t>> layers;  // dump lines with values
  std::map<int, std::string> layer_hashes;     // dump lines with a hash
  std::map<int, std::string> layer_names;
  int cycle_lines = 0;
  std::string result_text;  // from "outputs:" to the first layer line
};

AppOutput parse_app(const std::string& text) {
  AppOutput a;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::string word;
    in >> word;
    const bool in_result = !a.result_text.empty() && a.cycle_lines == 0 && word != "layer";
    if (word == "outputs:" || in_result) a.result_text += line + "\n";
    if (word == "outputs:") {
      a.outputs = parse_values(in);
    } else if (word == "dump") {
      int i = 0;
      std::string name, count;
      in >> i >> name >> count;
      a.layer_names[i] = name;
      if (!count.empty() && count.back() == ':') {
        a.layers[i] = parse_values(in);
      } else {
        std::string kind, hash;
        in >> kind >> hash;
        if (kind == "fnv1a64") a.layer_hashes[i] = hash;
      }
    } else if (word == "layer" && line.find(" cycles ") != std::string::npos) {
      ++a.cycle_lines;
    }
  }
  return a;
}

// main.c's WREN_DUMP_HASH: FNV-1a 64 of the values as int32 little-endian bytes.
std::string fnv1a64(const std::vector<int32_t>& values) {
  uint64_t h = 14695981039346656037ull;
  for (const int32_t v : values) {
    const auto u = static_cast<uint32_t>(v);
    for (int b = 0; b < 4; ++b) h = (h ^ ((u >> (8 * b)) & 0xFFu)) * 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

// The input as `wren run` reads it: a DORY input.txt, or an image cropped as
// the plan's post nodes say.
std::vector<std::byte> network_input(const runtime::Executor& ex, const fs::path& plan,
                                     const fs::path& file) {
  const LoadedPlan loaded = load_plan_file(plan);
  const perception::CropParams crop =
      runtime::resolve_perception(*loaded.plan(), ex.plan(), plan.string(), nullptr).params.crop;
  return evaluation::read_network_input(file.string(), ex.input_tensor(), crop);
}

class EmitApp : public ::testing::TestWithParam<std::tuple<Case, Build>> {};

TEST_P(EmitApp, BitExactWithTheRuntime) {
  const auto& [c, b] = GetParam();
  for (const char* tool : {"make", "cc", "riscv64-unknown-elf-gcc", b.tool})
    ASSERT_TRUE(have_tool(tool));
  const fs::path folder = find_data(fs::path("models") / c.folder);
  const fs::path input = std::strlen(c.input) ? find_data(c.input) : folder / "input.txt";
  const fs::path dir = work_dir() / fmt::format("{}_{}", c.name, b.name);
  fs::create_directories(dir);
  const fs::path plan = dir / "plan.wplan";
  std::string source = quote(folder / c.onnx);
  if (std::strlen(c.manifest)) {
    const char* repo = std::getenv("WREN_SOURCE_DIR");
    ASSERT_NE(repo, nullptr) << "WREN_SOURCE_DIR (set by ctest) names the repository";
    source = "--manifest " + quote(fs::path(repo) / c.manifest);
  }
  std::string args = c.compile_args;
  if (c.l2_bytes != 0) {
    const char* repo = std::getenv("WREN_SOURCE_DIR");
    ASSERT_NE(repo, nullptr) << "WREN_SOURCE_DIR (set by ctest) names the repository";
    const fs::path target = dir / "small_l2.toml";
    std::string toml = read_text(fs::path(repo) / "models/targets/gap8.toml");
    ASSERT_TRUE(replace_in_section(toml, "[l2]", "size_bytes", std::to_string(c.l2_bytes)));
    ASSERT_TRUE(replace_in_section(toml, "[l2]", "reserved_bytes", "0"));
    { std::ofstream(target, std::ios::binary) << toml; }
    args += " --target " + quote(target);
  }
  if (const std::size_t at = args.find("{data}"); at != std::string::npos)
    args.replace(at, 6, find_data("data").parent_path().string());
  const std::string budget =
      c.l1_budget_bytes ? fmt::format(" --l1-budget {}", c.l1_budget_bytes) : "";
  ASSERT_EQ(run_command(fmt::format("{} compile {}{} {} -o {} -q", wren_cli(), source, budget, args,
                                    quote(plan)))
                .exit_code,
            0);
  // The same input and ToF frame for `wren emit` and `wren run`.
  std::string frame_args = fmt::format("--input {}", quote(input));
  if (std::strlen(c.tof)) {
    frame_args += fmt::format(" --tof {} --time-ms {}", quote(find_data(fs::path(kFlight) / c.tof)),
                              c.tof_time_ms);
  }
  if (std::strlen(c.perception)) frame_args += fmt::format(" --perception {}", c.perception);
  const CommandResult emitted = run_command(fmt::format(
      "{} emit {} -o {} {}", wren_cli(), quote(plan), quote(dir / "emitted"), frame_args));
  ASSERT_EQ(emitted.exit_code, 0) << emitted.out;
  if (c.l2_bytes != 0) {
    const std::string config = read_text(dir / "emitted" / "net_config.h");
    EXPECT_EQ(config.find("#define WREN_NUM_BANDS 0 "), std::string::npos) << "no row bands";
  }
  sync_tree(dir / "emitted", dir / "project");

  const fs::path log = dir / "make.log";
  const CommandResult made = run_command(
      fmt::format("make -s -C {} {} DUMP={}", quote(dir / "project"), b.make_target, b.dump),
      log.string());
  ASSERT_EQ(made.exit_code, 0) << read_text(log);
  const CommandResult app = std::strlen(b.run) ? run_command(quote(dir / "project" / b.run)) : made;
  ASSERT_EQ(app.exit_code, 0) << app.out.substr(0, 2000);

  runtime::Executor ex(plan, {.mode = runtime::ExecMode::emulate, .keep_layer_outputs = true});
  const runtime::RunResult& want = ex.run(network_input(ex, plan, input));
  const AppOutput got = parse_app(app.out);

  // The GAP8 code path (Xpulp dot products) compiles for RV32.
  if (std::string(b.name) == "rv32") {
    const CommandResult gap8 = run_command(
        fmt::format("make -s -C {} check-gap8-compile", quote(dir / "project")), log.string());
    EXPECT_EQ(gap8.exit_code, 0) << read_text(log);
  }

  // `wren report --measured` reads the run back, one row per plan layer.
  { std::ofstream(dir / "run.txt", std::ios::binary) << app.out; }
  const CommandResult report = run_command(
      fmt::format("{} report {} --measured {}", wren_cli(), quote(plan), quote(dir / "run.txt")));
  EXPECT_EQ(report.exit_code, 0) << report.out;
  EXPECT_NE(report.out.find(std::string(b.name) == "rv32" ? "NOT GAP8 cycles" : "the build's own"),
            std::string::npos)
      << report.out;
  EXPECT_EQ(got.outputs, std::vector<int64_t>(want.outputs.begin(), want.outputs.end()));
  // The outputs and the post nodes' lines, as `wren run` prints them.
  const CommandResult run =
      run_command(fmt::format("{} run {} {}", wren_cli(), quote(plan), frame_args));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_EQ(got.result_text, run.out.substr(run.out.find("outputs:")));
  EXPECT_EQ(got.cycle_lines, static_cast<int>(want.layers.size()));
  ASSERT_EQ(got.layer_names.size(), want.layers.size());
  for (std::size_t i = 0; i < want.layers.size(); ++i) {
    const runtime::LayerOutput& l = want.layers[i];
    EXPECT_EQ(got.layer_names.at(static_cast<int>(i)), l.name);
    if (const auto h = got.layer_hashes.find(static_cast<int>(i)); h != got.layer_hashes.end()) {
      EXPECT_EQ(h->second, fnv1a64(l.values)) << "layer " << i << " " << l.name << " differs";
      continue;
    }
    const auto it = got.layers.find(static_cast<int>(i));
    ASSERT_NE(it, got.layers.end()) << "layer " << i << " not dumped";
    const std::vector<int64_t>& v = it->second;
    ASSERT_EQ(v.size(), l.values.size()) << "layer " << i << " " << l.name;
    std::size_t differ = 0, first = 0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] != l.values[k] && differ++ == 0) first = k;
    }
    EXPECT_EQ(differ, 0u) << "layer " << i << " " << l.name << ": " << differ << " of " << v.size()
                          << " differ, first at (" << first / l.c / l.w << "," << first / l.c % l.w
                          << "," << first % l.c << ") expected " << l.values[first] << " actual "
                          << v[first];
  }
}

std::string test_name(const ::testing::TestParamInfo<std::tuple<Case, Build>>& info) {
  return std::string(std::get<0>(info.param).name) + "_" + std::get<1>(info.param).name;
}

INSTANTIATE_TEST_SUITE_P(Models, EmitApp,
                         ::testing::Combine(::testing::ValuesIn(kCases),
                                            ::testing::ValuesIn(kBuilds)),
                         test_name);
INSTANTIATE_TEST_SUITE_P(HostModels, EmitApp,
                         ::testing::Combine(::testing::ValuesIn(kHostCases),
                                            ::testing::Values(kBuilds[0])),
                         test_name);

}  // namespace
}  // namespace wren::emit_test
