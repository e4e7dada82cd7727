// The quantized PULP-Dronet v2, compiled for the default GAP8 target, gives
// the same bits in the runtime's emulate mode (tiles, DMA, 8 emulated cores,
// checked guard zones), its fast mode, and the IR reference executor: every
// layer, element by element, on held-out and calibration images.
#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <string>

#include "plan_validator.h"
#include "shared_graph.h"
#include "wren/backend/compile.h"
#include "wren/backend/target.h"
#include "wren/frontend/heads.h"
#include "wren/runtime/executor.h"
#include "wren/schema/plan_reader.h"

namespace wren::frontend {
namespace {

const LoadedPlan& quantized_plan() {
  static const LoadedPlan plan = [] {
    backend::CompileResult r =
        backend::compile_graph(test::quantized_dronet().graph, backend::load_default_target(),
                               test::quantized_dronet().heads);
    return load_plan_bytes(std::move(r.plan_bytes), "pulp_dronet_v2 (float_ptq)");
  }();
  return plan;
}

LoadedPlan copy_plan() {
  const auto bytes = quantized_plan().bytes();
  return load_plan_bytes({bytes.begin(), bytes.end()}, "pulp_dronet_v2 (float_ptq)");
}

// "" when `got` equals the reference layer, else the first differing element.
std::string first_mismatch(const runtime::LayerOutput& got, const ir::TensorData& want) {
  if (got.h != want.shape.h || got.w != want.shape.w || got.c != want.shape.c)
    return "shape " + std::to_string(got.h) + "x" + std::to_string(got.w) + "x" +
           std::to_string(got.c);
  int differ = 0;
  std::string first;
  for (std::size_t i = 0; i < got.values.size(); ++i) {
    if (got.values[i] == want.at(i)) continue;
    if (differ++ == 0) {
      const std::size_t c = i % static_cast<std::size_t>(got.c);
      const std::size_t px = i / static_cast<std::size_t>(got.c);
      first = "(h " + std::to_string(px / static_cast<std::size_t>(got.w)) + ", w " +
              std::to_string(px % static_cast<std::size_t>(got.w)) + ", c " + std::to_string(c) +
              "): expected " + std::to_string(want.at(i)) + ", got " +
              std::to_string(got.values[i]);
    }
  }
  return differ == 0 ? "" : std::to_string(differ) + " elements differ, first " + first;
}

std::vector<std::filesystem::path> some_images() {
  const auto held = test::held_out_images(60);  // himax frames + every 60th flight frame
  std::vector<std::filesystem::path> picked = {held.at(0), held.at(4)};
  picked.insert(picked.end(), held.end() - 3, held.end());
  picked.push_back(formats::list_image_files(test::calibration_dir()).at(0));
  return picked;
}

TEST(QuantizedPlan, EmulateFastAndReferenceAgreeOnEveryLayer) {
  const ir::Graph& g = test::quantized_dronet().graph;
  runtime::ExecOptions emulate;
  emulate.mode = runtime::ExecMode::emulate;
  emulate.cores = 8;
  emulate.checked = true;
  emulate.keep_layer_outputs = true;
  runtime::ExecOptions fast;
  fast.mode = runtime::ExecMode::fast;
  fast.keep_layer_outputs = true;
  runtime::Executor ex_emulate(copy_plan(), emulate);
  runtime::Executor ex_fast(copy_plan(), fast);
  const auto images = some_images();
  ASSERT_EQ(images.size(), 6u);
  for (const auto& file : images) {
    SCOPED_TRACE(file.string());
    const formats::GrayImage img = formats::load_network_input(file, {});
    const std::vector<ir::TensorData> want = run_quantized(g, img);
    std::vector<std::byte> input(img.pixels.size());
    std::memcpy(input.data(), img.pixels.data(), input.size());
    for (runtime::Executor* ex : {&ex_emulate, &ex_fast}) {
      SCOPED_TRACE(runtime::exec_mode_name(ex->options().mode));
      const runtime::RunResult& r = ex->run(input);
      ASSERT_EQ(r.layers.size(), g.ops.size());
      for (std::size_t k = 0; k < g.ops.size(); ++k) {
        EXPECT_EQ(r.layers[k].name, g.ops[k].name);
        EXPECT_EQ(first_mismatch(r.layers[k], want[k]), "") << "layer " << g.ops[k].name;
      }
      const ir::TensorData& out = want.back();
      ASSERT_EQ(r.outputs.size(), static_cast<std::size_t>(out.elements()));
      for (std::size_t i = 0; i < r.outputs.size(); ++i) EXPECT_EQ(r.outputs[i], out.at(i));
    }
  }
}

TEST(QuantizedPlan, CarriesTheOutputDequantizationScale) {
  const ir::Graph& g = test::quantized_dronet().graph;
  runtime::ExecOptions fast;
  fast.mode = runtime::ExecMode::fast;
  runtime::Executor ex(copy_plan(), fast);
  const runtime::BoundPlan& plan = ex.plan();
  ASSERT_EQ(plan.outputs.size(), 1u);
  const runtime::BoundTensor& out = plan.tensors[static_cast<std::size_t>(plan.outputs[0])];
  EXPECT_EQ(out.scale, g.tensor(g.outputs[0]).scale);
  ASSERT_EQ(out.channel_scales.size(), 2u) << "one dequantization scale per FC row";
  EXPECT_EQ(out.channel_scales, g.tensor(g.outputs[0]).channel_scales);
  EXPECT_EQ(out.scale_of(plan.steering_index), g.tensor(g.outputs[0]).channel_scales[0]);
  const std::optional<runtime::OutputQuanta> quanta = runtime::output_quanta(plan);
  ASSERT_TRUE(quanta.has_value());
  EXPECT_EQ(quanta->steering, static_cast<float>(out.channel_scales[0]));
  EXPECT_EQ(quanta->collision, static_cast<float>(out.channel_scales[1])) << "rows differ";
  EXPECT_EQ(ex.input_tensor().scale, g.tensor(g.input).scale);
  const ir::OutputHeads& heads = test::quantized_dronet().heads;
  EXPECT_EQ(plan.steering_index, heads.steering_index);
  EXPECT_EQ(plan.collision_index, heads.collision_index);
  EXPECT_EQ(plan.collision_sigmoid, heads.collision_sigmoid);
}

TEST(QuantizedPlan, PassesTheIndependentValidatorAtSeveralBudgets) {
  // The fused first layer's tiles read the pool's halo of the conv's halo.
  for (uint32_t budget : {36700u, 20000u, 14000u}) {
    backend::Target t = backend::load_default_target();
    backend::set_l1_budget(t, budget);
    const LoadedPlan plan = load_plan_bytes(
        backend::compile_graph(test::quantized_dronet().graph, t).plan_bytes, "budget");
    std::string problems;
    for (const auto& p : testing::validate_plan(*plan.plan())) problems += p + "\n";
    EXPECT_TRUE(problems.empty()) << "budget " << budget << ":\n" << problems;
    EXPECT_EQ(plan->nodes()->Get(0)->op(), fb::OpType::conv2d_maxpool);
    EXPECT_GT(plan->nodes()->Get(0)->tiles()->size(), 1u);
  }
  // And it sees a fused tile that reads one input row too low or pools the
  // wrong conv rows.
  for (int mutation = 0; mutation < 2; ++mutation) {
    std::unique_ptr<fb::PlanT> p = quantized_plan().unpack();
    fb::TileT& tile = *p->nodes.at(0)->tiles.at(1);
    if (mutation == 0) {
      ++tile.in_row_begin;
    } else {
      auto* params = tile.params.AsConv2dMaxpoolParams();
      ASSERT_NE(params, nullptr);
      ++params->pool->pad_top;
    }
    const LoadedPlan bad = load_plan_bytes(pack_plan(*p), "mutated");
    EXPECT_FALSE(testing::validate_plan(*bad.plan()).empty()) << "mutation " << mutation;
  }
}

TEST(QuantizedPlan, CarriesEveryActivationsChannelScales) {
  // The first conv's per-channel steps survive compile + bind, so that
  // `wren accuracy PLAN` compares its layers on the right scale.
  const ir::Graph& g = test::quantized_dronet().graph;
  runtime::Executor ex(copy_plan(), runtime::ExecOptions{});
  int per_channel = 0;
  for (const runtime::BoundTensor& t : ex.plan().tensors) {
    for (const ir::Tensor& src : g.tensors) {
      if (src.name != t.name) continue;
      EXPECT_EQ(t.channel_scales, src.channel_scales) << t.name;
      EXPECT_EQ(t.scale, src.scale) << t.name;
      EXPECT_EQ(t.copies, src.copies) << t.name;
      per_channel += !t.channel_scales.empty();
    }
  }
  EXPECT_GE(per_channel, 2) << "the first conv + max pool and the FC output";
}

}  // namespace
}  // namespace wren::frontend
