#include "valid_inputs.h"

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "random_net.h"
#include "synthetic_net.h"
#include "wren/backend/compile.h"
#include "wren/backend/target.h"
#include "wren/base/error.h"
#include "wren/formats/dory_golden.h"
#include "wren/ir/reference_executor.h"  // random_net.h uses ir::TensorData

namespace wren::fuzz {

namespace fs = std::filesystem;

namespace {

std::vector<uint8_t> bytes_of(std::string_view s) {
  return {s.begin(), s.end()};
}

std::vector<uint8_t> read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(ErrorCode::io, "{}: cannot read seed source", file.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<SeedFile> onnx_seeds() {
  std::vector<SeedFile> out;
  for (auto dialect : {test::TestDialect::nemo, test::TestDialect::quantlab}) {
    for (bool heads : {true, false}) {
      const unsigned seed = 7u + static_cast<unsigned>(out.size());
      test::SyntheticNet net(
          {.dialect = dialect, .c = 1, .h = 12, .w = 12, .seed = seed, .heads = heads});
      out.push_back({fmt::format("synthetic_{}.onnx", out.size()),
                     bytes_of(net.builder().model().SerializeAsString())});
    }
  }
  return out;
}

std::vector<SeedFile> plan_seeds() {
  const backend::Target target = backend::load_default_target();
  std::vector<SeedFile> out;
  for (uint32_t seed : {1u, 2u, 3u}) {
    const ir::Graph g = exec_test::RandomNetBuilder(seed).build();
    out.push_back(
        {fmt::format("random_{}.wplan", seed), backend::compile_graph(g, target).plan_bytes});
  }
  // A fused conv + copies + max pool split into tiles.
  backend::Target small = target;
  backend::set_l1_budget(small, 3000);
  out.push_back({"first_layer.wplan",
                 backend::compile_graph(exec_test::RandomNetBuilder(4).build_first_layer(), small)
                     .plan_bytes});
  // Activations in L3, their layers in row bands (L2 of a few KB).
  for (uint32_t seed = 1; seed < 40; ++seed) {
    backend::Target tiny = target;
    tiny.l2_bytes = 6144, tiny.l2_reserved_bytes = 0;
    try {
      out.push_back(
          {"l3_bands.wplan",
           backend::compile_graph(exec_test::RandomNetBuilder(seed).build(), tiny).plan_bytes});
      break;
    } catch (const Error& e) {
      if (e.code() != ErrorCode::does_not_fit) throw;
    }
  }
  return out;
}

std::vector<SeedFile> tof_seeds() {
  std::mt19937 rng(5);
  std::vector<SeedFile> out;
  for (int frames : {1, 2}) {
    std::string text;
    for (int f = 0; f < frames; ++f) {
      text += fmt::format("{},0,0\n", 1000 + 66 * f);
      for (int z = 0; z < 64; ++z) {
        text += fmt::format("{},{},{}\n", rng() % 4000, rng() % 2, z % 3 == 0 ? 5 : 9);
      }
    }
    out.push_back({fmt::format("frames_{}.csv", frames), bytes_of(text)});
  }
  return out;
}

std::vector<SeedFile> golden_seeds() {
  formats::GoldenTensor t;
  t.name = "ConvBNRelu0";
  t.shape = {2, 2, 3};
  for (int i = 0; i < 12; ++i) t.values.push_back(i * 7 % 13);
  t.style = formats::GoldenStyle::decimal;
  std::vector<SeedFile> out{{"activation_decimal.txt", bytes_of(formats::format_dory_golden(t))}};
  // DORY's dscnn_test writes the same header without its "# ".
  out.push_back({"activation_no_hash.txt", bytes_of(formats::format_dory_golden(t).substr(2))});
  t.name = "fc";
  t.shape = {3};
  t.values = {-3415, 0, 503};
  t.style = formats::GoldenStyle::integer;
  out.push_back({"output_integer.txt", bytes_of(formats::format_dory_golden(t))});
  return out;
}

std::vector<SeedFile> image_seeds() {
  cv::Mat gray(12, 16, CV_8UC1);
  cv::randu(gray, 0, 255);
  std::vector<SeedFile> out;
  for (const char* ext : {".png", ".pgm", ".jpg"}) {
    SeedFile f{std::string("gray") + ext, {}};
    cv::imencode(ext, gray, f.bytes);
    out.push_back(std::move(f));
  }
  SeedFile colour{"colour.png", {}};
  cv::imencode(".png", cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30)), colour.bytes);
  out.push_back(std::move(colour));
  return out;
}

}  // namespace

std::vector<SeedFile> seed_files(std::string_view target, const fs::path& source_dir) {
  if (target == "onnx_import") return onnx_seeds();
  if (target == "plan_bind") return plan_seeds();
  if (target == "tof_csv") return tof_seeds();
  if (target == "dory_golden") return golden_seeds();
  if (target == "image") return image_seeds();
  if (target == "manifest") {
    std::vector<SeedFile> out;
    for (const char* name : {"nemo-dronet.toml", "quantlab-dronet-v3.toml", "pulp-dronet.toml"}) {
      out.push_back({name, read(source_dir / "models" / name)});
    }
    return out;
  }
  if (target == "target_toml")
    return {{"gap8.toml", read(source_dir / "models/targets/gap8.toml")}};
  if (target == "fusion_table")
    return {{"default.toml", read(source_dir / "models/fusion/default.toml")}};
  fail(ErrorCode::usage, "no seeds for fuzz target '{}'", target);
}

}  // namespace wren::fuzz
