// Every post-node parameter survives manifest -> compile -> plan file -> load.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "postproc_support.h"
#include "wren/backend/compile.h"
#include "wren/backend/target.h"
#include "wren/formats/manifest.h"
#include "wren/frontend/import.h"
#include "wren/runtime/post_process.h"

namespace wren {
namespace {

namespace fs = std::filesystem;

// Every value differs from the perception defaults, so a field that is not
// stored (or read back from the wrong slot) shows up.
constexpr const char* kManifest = R"(
[model]
file = "models/nemo-dronet/model_int.onnx"
dialect = "nemo"
[input]
camera_width = 320
camera_height = 240
crop_top = 20
crop_left = 60
width = 200
height = 200
[outputs]
quantum = 0.0005
steering_index = 1
collision_index = 0
collision_sigmoid = false
collision_quantum = 0.002
[perception]
mode = "local"
[local_perception]
sigma = 1.5
max_range_mm = 3500
invalid_zones = "nearest_valid"
tie_break = "nearest_centre"
[fusion]
eta = 0.2
table = "swapped.toml"
[control]
target_speed_mps = 1.25
max_yaw_rate_dps = 45.0
target_height_m = 0.75
react_mm = 1500
slow_mm = 800
stop_mm = 300
level_far = 0.9
level_react = 0.6
level_slow = 0.2
level_stop = 0.05
[filter]
low_pass = true
alpha_forward = 0.4
alpha_yaw = 0.2
emergency_brake = true
brake_collision = 0.8
)";

// Not the default table: the opposite-side cells agree and straight/straight turns.
constexpr const char* kFusionTable = R"(
[left]
left = { agreement = 1, yaw = 0.5 }
straight = { agreement = 0, yaw = 1.0 }
right = { agreement = 1, yaw = -0.5 }
[straight]
left = { agreement = 0, yaw = 1.0 }
straight = { agreement = 1, yaw = 0.5 }
right = { agreement = 0, yaw = -1.0 }
[right]
left = { agreement = 1, yaw = 0.5 }
straight = { agreement = 0, yaw = -1.0 }
right = { agreement = 1, yaw = 0.0 }
)";

class RoundTrip : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("wren-postproc-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "manifest.toml") << kManifest;
    std::ofstream(dir_ / "swapped.toml") << kFusionTable;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RoundTrip, EveryParameterOfACompiledPlanReadsBackAsTheManifest) {
  const formats::ModelManifest manifest = formats::load_manifest(dir_ / "manifest.toml");
  // The replaced table really differs from the default.
  ASSERT_NE(manifest.perception.fusion.table.agreement,
            perception::default_fusion_table().agreement);

  const frontend::ImportedModel imported =
      frontend::import_onnx(formats::resolve_model_file(manifest));
  const ir::Graph& graph = imported.graph;
  const backend::CompileResult compiled =
      backend::compile_graph(graph, backend::load_default_target(), imported.heads);
  const fs::path plan_file = dir_ / "net.wplan";
  backend::write_plan_file(plan_file,
                           backend::with_post_nodes(compiled.plan_bytes, manifest.perception,
                                                    manifest.fusion_table_file.string()));

  const LoadedPlan plan = load_plan_file(plan_file);
  const runtime::PostProcess post(*plan.plan(), plan_file.string());
  test::expect_perception_params_equal(post.params(), manifest.perception);

  // The chain order, the tensors the crop writes and the decode reads, and
  // the recorded table file.
  const auto& nodes = *plan->post_nodes();
  ASSERT_EQ(nodes.size(), 6u);
  const char* kinds[] = {"crop", "decode", "local_perception", "fusion", "control", "filter"};
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(nodes[i]->kind()->str(), kinds[i]);
  EXPECT_EQ(nodes[0]->outputs()->Get(0), plan->input());
  ASSERT_EQ(nodes[1]->inputs()->size(), plan->outputs()->size());
  for (size_t i = 0; i < plan->outputs()->size(); ++i) {
    EXPECT_EQ(nodes[1]->inputs()->Get(i), plan->outputs()->Get(i));
  }
  EXPECT_EQ(nodes[3]->fusion()->table_source()->str(), manifest.fusion_table_file.string());

  // The layers are untouched by adding the post nodes.
  const LoadedPlan bare = load_plan_bytes(compiled.plan_bytes, "bare");
  EXPECT_EQ(plan->nodes()->size(), bare->nodes()->size());
  ASSERT_EQ(plan->weights()->size(), bare->weights()->size());
  EXPECT_TRUE(
      std::equal(plan->weights()->begin(), plan->weights()->end(), bare->weights()->begin()));
  EXPECT_EQ(plan->total_cycles(), bare->total_cycles());
}

TEST(RoundTripDefaults, TheShippedManifestRoundTripsWithItsDefaults) {
  const formats::ModelManifest manifest =
      formats::load_manifest(postproc_test::source_dir() / "models/nemo-dronet.toml");
  auto plan = postproc_test::plan_with_post_nodes(manifest.perception);
  const auto bytes = pack_plan(*plan);
  const LoadedPlan loaded = load_plan_bytes(bytes, "defaults");
  test::expect_perception_params_equal(runtime::read_post_nodes(*loaded.plan(), "defaults"),
                                       manifest.perception);
}

}  // namespace
}  // namespace wren
