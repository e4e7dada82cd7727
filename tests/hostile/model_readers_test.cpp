// Truncated, bit-flipped, oversized and empty ONNX models and plans. A model
// is Error(invalid_model), a plan Error(invalid_plan) — also a plan that
// verifies but whose offsets, sizes, tile buffers or kernel ids point outside
// its arenas or tables (the bind phase's job).
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <filesystem>
#include <string>

#include "hostile_support.h"
#include "valid_inputs.h"
#include "wren/frontend/import.h"
#include "wren/runtime/memory.h"
#include "wren/runtime/plan_binding.h"
#include "wren/schema/plan_reader.h"

namespace wren::hostile {
namespace {

using fuzz::seed_files;

// ---- ONNX ----

void import_model(const std::vector<uint8_t>& b) {
  (void)frontend::import_onnx(write_temp("model.onnx", b));
}

std::vector<uint8_t> serialized(const onnx::ModelProto& m) {
  const std::string s = m.SerializeAsString();
  return {s.begin(), s.end()};
}

onnx::ModelProto parsed(const std::vector<uint8_t>& b) {
  onnx::ModelProto m;
  EXPECT_TRUE(m.ParseFromArray(b.data(), static_cast<int>(b.size())));
  return m;
}

TEST(HostileOnnx, TheSeedsImport) {
  for (const auto& seed : seed_files("onnx_import", source_dir())) {
    EXPECT_FALSE(failure_of([&] { import_model(seed.bytes); }).has_value()) << seed.name;
  }
}

TEST(HostileOnnx, EmptyIsInvalidModel) {
  test::expect_error([] { import_model({}); }, ErrorCode::invalid_model, "empty");
  test::expect_error([] { (void)frontend::check_onnx(write_temp("empty.onnx", {})); },
                     ErrorCode::invalid_model, {});
}

TEST(HostileOnnx, TruncationsAreInvalidModel) {
  const std::vector<uint8_t> model = seed_files("onnx_import", source_dir()).front().bytes;
  for (const auto& cut : truncations(model, 60))
    test::expect_error([&] { import_model(cut); }, ErrorCode::invalid_model, {});
}

TEST(HostileOnnx, BitFlipsAreInvalidModelOrAccepted) {
  const std::vector<uint8_t> model = seed_files("onnx_import", source_dir()).front().bytes;
  EXPECT_GT(flips_rejected(model, 150, {ErrorCode::invalid_model}, import_model), 10);
}

TEST(HostileOnnx, HugeConstantShapeIsInvalidModelWithoutAllocating) {
  onnx::ModelProto m = parsed(seed_files("onnx_import", source_dir()).front().bytes);
  auto* init = m.mutable_graph()->mutable_initializer(0);
  init->clear_dims();
  init->add_dims(int64_t{1} << 40);
  init->add_dims(int64_t{1} << 40);  // 2^80 elements: the count would wrap to 0
  init->clear_raw_data();
  init->clear_float_data();
  init->set_raw_data("");
  test::expect_error([&] { import_model(serialized(m)); }, ErrorCode::invalid_model,
                     "kMaxTensorElements");
}

TEST(HostileOnnx, HugeInputShapeIsInvalidModel) {
  onnx::ModelProto m = parsed(seed_files("onnx_import", source_dir()).front().bytes);
  auto* shape =
      m.mutable_graph()->mutable_input(0)->mutable_type()->mutable_tensor_type()->mutable_shape();
  shape->mutable_dim(2)->set_dim_value(int64_t{1} << 32);  // would wrap to 0 as an int
  shape->mutable_dim(3)->set_dim_value(int64_t{1} << 32);
  test::expect_error([&] { import_model(serialized(m)); }, ErrorCode::invalid_model,
                     "kMaxInputElements");
}

TEST(HostileOnnx, OversizedFileIsRejectedBeforeReading) {
  const auto big = write_temp("big.onnx", {});
  std::filesystem::resize_file(big, (std::uintmax_t{512} << 20) + 1);  // sparse
  test::expect_error([&] { (void)frontend::import_onnx(big); }, ErrorCode::invalid_model,
                     "size limit");
  std::filesystem::remove(big);
}

// ---- plans ----

void bind_bytes(const std::vector<uint8_t>& b) {
  const LoadedPlan plan = load_plan_bytes(b, "hostile.wplan");
  const runtime::Memories memories(runtime::plan_arena_sizes(plan));
  (void)runtime::bind_plan(plan, {.cores = 8}, memories);
}

std::vector<uint8_t> plan_seed() {
  return seed_files("plan_bind", source_dir()).front().bytes;
}

template <class Edit>
std::vector<uint8_t> edited(Edit edit) {
  auto plan = load_plan_bytes(plan_seed(), "seed.wplan").unpack();
  edit(*plan);
  return pack_plan(*plan);
}

TEST(HostilePlan, TheSeedsBind) {
  for (const auto& seed : seed_files("plan_bind", source_dir())) {
    EXPECT_FALSE(failure_of([&] { bind_bytes(seed.bytes); }).has_value()) << seed.name;
  }
}

TEST(HostilePlan, EmptyTruncatedAndFlippedAreInvalidPlan) {
  test::expect_error([] { bind_bytes({}); }, ErrorCode::invalid_plan, "hostile.wplan");
  const std::vector<uint8_t> plan = plan_seed();
  for (const auto& cut : truncations(plan, 100))
    test::expect_error([&] { bind_bytes(cut); }, ErrorCode::invalid_plan, {});
  EXPECT_GT(flips_rejected(plan, 300, {ErrorCode::invalid_plan}, bind_bytes), 10);
}

TEST(HostilePlan, OversizedArenasAreInvalidPlan) {
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.target->l2_bytes = 0xFFFFFFFFu; })); },
      ErrorCode::invalid_plan, "l2");
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.target->l3_bytes = 0xFFFFFFFFu; })); },
      ErrorCode::invalid_plan, "l3");
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.target->l1_bytes = 0xFFFFFFFFu; })); },
      ErrorCode::invalid_plan, "l1");
}

TEST(HostilePlan, TensorOutsideL2IsInvalidPlan) {
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.tensors.back()->offset = 0xFFFFFF00u; })); },
      ErrorCode::invalid_plan, {});
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.tensors.back()->bytes = 0xFFFFFFFFu; })); },
      ErrorCode::invalid_plan, {});
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.tensors.front()->h = 1 << 30; })); },
      ErrorCode::invalid_plan, {});
}

TEST(HostilePlan, TileBuffersOutsideL1AreInvalidPlan) {
  test::expect_error(
      [] {
        bind_bytes(edited([](fb::PlanT& p) {
          p.nodes.front()->tiles.front()->buffers.front()->offset = 0xFFFFFFF0u;
        }));
      },
      ErrorCode::invalid_plan, {});
  test::expect_error(
      [] {
        bind_bytes(edited([](fb::PlanT& p) {
          p.nodes.front()->tiles.front()->buffers.front()->bytes = 0xFFFFFFF0u;
        }));
      },
      ErrorCode::invalid_plan, {});
  test::expect_error(
      [] {
        bind_bytes(edited([](fb::PlanT& p) {
          auto& dma = p.nodes.front()->tiles.front()->dma_in;
          ASSERT_FALSE(dma.empty());
          const fb::DmaTransfer d = dma.front();
          dma.front() =
              fb::DmaTransfer(d.src_level(), d.src_offset(), d.dst_level(), 0xFFFFFF00u,
                              d.inner_bytes(), d.count_1(), d.src_stride_1(), d.dst_stride_1(),
                              d.count_2(), d.src_stride_2(), d.dst_stride_2());
        }));
      },
      ErrorCode::invalid_plan, {});
}

TEST(HostilePlan, TileCountsAndKernelIdsOutOfRangeAreInvalidPlan) {
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.nodes.front()->kernel = 250; })); },
      ErrorCode::invalid_plan, "kernel");
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.nodes.front()->tiles.clear(); })); },
      ErrorCode::invalid_plan, {});
  test::expect_error(
      [] { bind_bytes(edited([](fb::PlanT& p) { p.nodes.front()->output = 1 << 20; })); },
      ErrorCode::invalid_plan, {});
  test::expect_error([] { bind_bytes(edited([](fb::PlanT& p) { p.input = -5; })); },
                     ErrorCode::invalid_plan, {});
}

}  // namespace
}  // namespace wren::hostile
