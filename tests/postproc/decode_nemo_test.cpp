// The NEMO plan's decode node on the golden outputs, and its crop node.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "postproc_support.h"
#include "wren/formats/manifest.h"
#include "wren/runtime/post_process.h"

namespace wren {
namespace {

namespace p = perception;

runtime::PostProcess nemo_post(std::vector<uint8_t>& bytes) {
  const formats::ModelManifest manifest =
      formats::load_manifest(postproc_test::source_dir() / "models/nemo-dronet.toml");
  bytes = pack_plan(*postproc_test::plan_with_post_nodes(manifest.perception));
  return runtime::PostProcess(*load_plan_bytes(bytes, "nemo").plan(), "nemo");
}

TEST(DecodeNemo, GoldenOutputsGiveRightTurnAndCollisionProbability) {
  std::vector<uint8_t> bytes;
  const runtime::PostProcess post = nemo_post(bytes);
  // FC outputs of the NEMO golden input (models/nemo-dronet/out_layer*.txt).
  const std::vector<int32_t> raw = {-3415, -503};
  const p::CnnOutputs cnn = post.decode(raw);
  EXPECT_EQ(cnn.steering, -1.0f);  // -3415 * 0.0006 = -2.049, clamped
  const float logit = -503.0f * 0.0006f;
  EXPECT_EQ(cnn.collision, 1.0f / (1.0f + std::exp(-logit)));
  EXPECT_NEAR(cnn.collision, 0.4251, 1e-4);  // sigmoid(-0.3018)

  p::PerceptionState state;
  const p::PerceptionOutput global = post.run(raw, nullptr, p::PerceptionMode::global, state);
  EXPECT_EQ(global.cnn_class, p::Direction::right);
  EXPECT_EQ(global.yaw_rate_dps, -60.0f);
  EXPECT_EQ(global.forward_mps, 1.5f * (1.0f - cnn.collision));
}

TEST(DecodeNemo, CropNodeCutsTheCameraWindowAndPassesNetworkSizedFrames) {
  std::vector<uint8_t> bytes;
  const runtime::PostProcess post = nemo_post(bytes);
  std::vector<uint8_t> camera(324 * 244);
  for (size_t i = 0; i < camera.size(); ++i) camera[i] = static_cast<uint8_t>(i * 7 + i / 324);
  std::vector<uint8_t> out(200 * 200);
  post.crop(camera, 324, 244, out);
  for (int r = 0; r < 200; r += 37) {
    for (int c = 0; c < 200; c += 23) {
      ASSERT_EQ(out[static_cast<size_t>(r * 200 + c)],
                camera[static_cast<size_t>((r + 44) * 324 + c + 62)]);
    }
  }
  std::vector<uint8_t> same(out.size());
  post.crop(out, 200, 200, same);
  EXPECT_EQ(same, out);
  postproc_test::expect_error([&] { post.crop(out, 100, 400, same); }, ErrorCode::invalid_data, "");
}

}  // namespace
}  // namespace wren
