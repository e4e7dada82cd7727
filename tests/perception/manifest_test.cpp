#include "wren/formats/manifest.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support.h"

namespace wren::formats {
namespace {

namespace fs = std::filesystem;
using perception::test::expect_error;
using perception::test::source_dir;

// Every perception parameter equal to the built-in defaults.
void expect_default_perception(const perception::PerceptionParams& p) {
  const perception::PerceptionParams d;
  EXPECT_EQ(p.mode, d.mode);
  EXPECT_EQ(p.crop.camera_width, d.crop.camera_width);
  EXPECT_EQ(p.crop.camera_height, d.crop.camera_height);
  EXPECT_EQ(p.crop.top, d.crop.top);
  EXPECT_EQ(p.crop.left, d.crop.left);
  EXPECT_EQ(p.crop.width, d.crop.width);
  EXPECT_EQ(p.crop.height, d.crop.height);
  EXPECT_EQ(p.decode.steering_index, d.decode.steering_index);
  EXPECT_EQ(p.decode.collision_index, d.decode.collision_index);
  EXPECT_EQ(p.decode.collision_sigmoid, d.decode.collision_sigmoid);
  EXPECT_EQ(p.local.sigma, d.local.sigma);
  EXPECT_EQ(p.local.max_range_mm, d.local.max_range_mm);
  EXPECT_EQ(p.local.invalid_zones, d.local.invalid_zones);
  EXPECT_EQ(p.local.tie_break, d.local.tie_break);
  EXPECT_EQ(p.local.kernel_q15, d.local.kernel_q15);
  EXPECT_EQ(p.fusion.eta, d.fusion.eta);
  EXPECT_EQ(p.fusion.table.agreement, d.fusion.table.agreement);
  EXPECT_EQ(p.fusion.table.yaw_half_steps, d.fusion.table.yaw_half_steps);
  EXPECT_EQ(p.control.target_speed_mps, d.control.target_speed_mps);
  EXPECT_EQ(p.control.max_yaw_rate_dps, d.control.max_yaw_rate_dps);
  EXPECT_EQ(p.control.target_height_m, d.control.target_height_m);
  EXPECT_EQ(p.control.staircase.react_mm, d.control.staircase.react_mm);
  EXPECT_EQ(p.control.staircase.slow_mm, d.control.staircase.slow_mm);
  EXPECT_EQ(p.control.staircase.stop_mm, d.control.staircase.stop_mm);
  EXPECT_EQ(p.control.staircase.level_far, d.control.staircase.level_far);
  EXPECT_EQ(p.control.staircase.level_react, d.control.staircase.level_react);
  EXPECT_EQ(p.control.staircase.level_slow, d.control.staircase.level_slow);
  EXPECT_EQ(p.control.staircase.level_stop, d.control.staircase.level_stop);
  EXPECT_EQ(p.filter.low_pass, d.filter.low_pass);
  EXPECT_EQ(p.filter.alpha_forward, d.filter.alpha_forward);
  EXPECT_EQ(p.filter.alpha_yaw, d.filter.alpha_yaw);
  EXPECT_EQ(p.filter.emergency_brake, d.filter.emergency_brake);
  EXPECT_EQ(p.filter.brake_collision, d.filter.brake_collision);
}

TEST(Manifest, ShippedManifestsLoadWithTheDocumentedDefaults) {
  const struct {
    const char* file;
    ModelDialect dialect;
    InputNormalisation normalisation;
    bool has_quantum;
  } cases[] = {
      {"models/pulp-dronet.toml", ModelDialect::float_onnx, InputNormalisation::unit, false},
      {"models/nemo-dronet.toml", ModelDialect::nemo, InputNormalisation::none, true},
      {"models/quantlab-dronet-v3.toml", ModelDialect::quantlab, InputNormalisation::none, true},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const ModelManifest m = load_manifest(source_dir() / c.file);
    EXPECT_EQ(m.dialect, c.dialect);
    EXPECT_EQ(m.normalisation, c.normalisation);
    EXPECT_EQ(m.output_quantum.has_value(), c.has_quantum);
    if (c.has_quantum) {
      EXPECT_EQ(*m.output_quantum, 0.0006f);
      EXPECT_EQ(m.perception.decode.quantum, 0.0006f);
    }
    EXPECT_EQ(m.fusion_table_file,
              (source_dir() / "models/fusion/default.toml").lexically_normal());
    EXPECT_TRUE(fs::exists(resolve_model_file(m))) << m.model_file;
    expect_default_perception(m.perception);
  }
}

TEST(Manifest, AbsentKeysTakeDefaults) {
  const ModelManifest m =
      parse_manifest("[model]\nfile = \"models/x.onnx\"\ndialect = \"float\"\n", "/tmp/m.toml");
  EXPECT_EQ(m.model_file, "models/x.onnx");
  EXPECT_FALSE(m.output_quantum.has_value());
  EXPECT_TRUE(m.fusion_table_file.empty());
  expect_default_perception(m.perception);
}

TEST(Manifest, ReadsEveryOverride) {
  const ModelManifest m = parse_manifest(R"(
[model]
file = "models/y.onnx"
dialect = "quantlab"
[outputs]
quantum = 0.001
steering_index = 1
collision_index = 0
[perception]
mode = "local"
[local_perception]
sigma = 2
max_range_mm = 3000
invalid_zones = "nearest_valid"
tie_break = "nearest_centre"
[fusion]
eta = 0.2
[control]
target_speed_mps = 1.0
react_mm = 1500
level_react = 0.6
[filter]
low_pass = true
alpha_yaw = 0.5
emergency_brake = true
brake_collision = 0.8
)",
                                         "/tmp/m.toml");
  const auto& p = m.perception;
  EXPECT_EQ(p.decode.quantum, 0.001f);
  EXPECT_EQ(p.decode.steering_index, 1);
  EXPECT_EQ(p.mode, perception::PerceptionMode::local);
  EXPECT_EQ(p.local.sigma, 2.0f);
  EXPECT_EQ(p.local.kernel_q15, perception::gaussian_kernel_q15(2.0f));
  EXPECT_EQ(p.local.max_range_mm, 3000);
  EXPECT_EQ(p.local.invalid_zones, perception::InvalidZonePolicy::nearest_valid);
  EXPECT_EQ(p.local.tie_break, perception::ArgmaxTieBreak::nearest_centre);
  EXPECT_EQ(p.fusion.eta, 0.2f);
  EXPECT_EQ(p.control.target_speed_mps, 1.0f);
  EXPECT_EQ(p.control.staircase.react_mm, 1500);
  EXPECT_EQ(p.control.staircase.level_react, 0.6f);
  EXPECT_TRUE(p.filter.low_pass);
  EXPECT_EQ(p.filter.alpha_yaw, 0.5f);
  EXPECT_TRUE(p.filter.emergency_brake);
  EXPECT_EQ(p.filter.brake_collision, 0.8f);
}

TEST(Manifest, ErrorsNameTheFileAndKey) {
  const std::string head = "[model]\nfile = \"models/x.onnx\"\ndialect = \"float\"\n";
  const auto parse = [](const std::string& text) {
    return [text] { parse_manifest(text, "/tmp/bad.toml"); };
  };
  expect_error(parse(head + "[local_perception]\nsigmaa = 1.0\n"), ErrorCode::invalid_config,
               {"/tmp/bad.toml", "unknown key 'local_perception.sigmaa'"});
  expect_error(parse(head + "[tof]\n"), ErrorCode::invalid_config, {"unknown section [tof]"});
  expect_error(parse(head + "[control]\nreact_mm = \"far\"\n"), ErrorCode::invalid_config,
               {"/tmp/bad.toml:5:", "'control.react_mm' must be an integer, got a string"});
  expect_error(parse(head + "[control]\nreact_mm = 1.5\n"), ErrorCode::invalid_config,
               {"must be an integer"});
  expect_error(parse(head + "[local_perception]\ninvalid_zones = \"skip\"\n"),
               ErrorCode::invalid_config,
               {"'local_perception.invalid_zones'", "'skip'", "max_range"});
  expect_error(parse("[model]\ndialect = \"nemo\"\n"), ErrorCode::invalid_config,
               {"missing key 'model.file'"});
  expect_error(parse("[model]\nfile = \"a.onnx\"\ndialect = \"tflite\"\n"),
               ErrorCode::invalid_config, {"'model.dialect'", "'tflite'"});
  expect_error(parse("[model]\nfile = \"a.onnx\"\ndialect = \"nemo\"\n"), ErrorCode::invalid_config,
               {"missing key 'outputs.quantum'"});
  expect_error(parse("[model]\nfile = \"/abs/a.onnx\"\ndialect = \"float\"\n"),
               ErrorCode::invalid_config, {"relative to the data root"});
  expect_error(parse(head + "[control]\nslow_mm = 2000\n"), ErrorCode::invalid_config,
               {"/tmp/bad.toml:", "react > slow > stop"});
  expect_error(parse(head + "[local_perception]\nsigma = -1\n"), ErrorCode::invalid_config,
               {"/tmp/bad.toml: ", "sigma"});
  expect_error(parse(head + "[fusion]\ntable = \"no/such.toml\"\n"), ErrorCode::io,
               {"/tmp/no/such.toml"});
  expect_error(parse(head + "[outputs]\nsteering_index = 5000000000\n"), ErrorCode::invalid_config,
               {"'outputs.steering_index'", "out of range"});
  expect_error(parse(head + "model = 3\n"), ErrorCode::invalid_config, {"/tmp/bad.toml:"});
  expect_error([] { load_manifest("/nonexistent/m.toml"); }, ErrorCode::io,
               {"/nonexistent/m.toml"});
}

}  // namespace
}  // namespace wren::formats
