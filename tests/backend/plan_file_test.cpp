#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_graphs.h"
#include "wren/backend/compile.h"
#include "wren/base/error.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

std::vector<uint8_t> dronet_plan() {
  static const std::vector<uint8_t> bytes =
      compile_graph(testing::make_dronet_graph(), load_default_target()).plan_bytes;
  return bytes;
}

ErrorCode load_error(std::vector<uint8_t> bytes) {
  try {
    load_plan_bytes(std::move(bytes), "test.wplan");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    EXPECT_NE(std::string(e.what()).find("test.wplan"), std::string::npos);
    return e.code();
  }
  return ErrorCode::internal;  // loaded fine
}

TEST(PlanFile, WriteLoadRoundTrip) {
  const auto path = std::filesystem::temp_directory_path() / "wren_plan_file_test.wplan";
  const std::vector<uint8_t> bytes = dronet_plan();
  write_plan_file(path, bytes);
  const LoadedPlan plan = load_plan_file(path);
  EXPECT_EQ(std::vector<uint8_t>(plan.bytes().begin(), plan.bytes().end()), bytes);
  EXPECT_EQ(plan->schema_version(), kPlanSchemaVersion);
  EXPECT_EQ(plan->model_name()->str(), "pulp-dronet-synthetic");
  EXPECT_EQ(plan->target()->name()->str(), "gap8");
  EXPECT_NE(plan->target()->description_toml()->str().find("[cluster]"), std::string::npos);
  // The object API copy packs back to a plan with the same content.
  const std::unique_ptr<fb::PlanT> native = plan.unpack();
  const LoadedPlan again = load_plan_bytes(pack_plan(*native), "again");
  EXPECT_EQ(again->nodes()->size(), plan->nodes()->size());
  EXPECT_EQ(again->total_cycles(), plan->total_cycles());
  EXPECT_EQ(again->weights()->size(), plan->weights()->size());
  std::filesystem::remove(path);
  // No temporary left behind.
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path())) {
    EXPECT_EQ(entry.path().filename().string().find("wren_plan_file_test.wplan.tmp"),
              std::string::npos);
  }
}

TEST(PlanFile, CompileIsDeterministic) {
  EXPECT_EQ(compile_graph(testing::make_dronet_graph(), load_default_target()).plan_bytes,
            dronet_plan());
}

TEST(PlanFile, TruncatedPlansAreRejected) {
  const std::vector<uint8_t> bytes = dronet_plan();
  for (std::size_t keep : {std::size_t{0}, std::size_t{3}, std::size_t{7}, std::size_t{64},
                           bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_EQ(
        load_error(std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(keep))),
        ErrorCode::invalid_plan)
        << keep;
  }
}

TEST(PlanFile, WrongIdentifierAndCorruptOffsetsAreRejected) {
  std::vector<uint8_t> bytes = dronet_plan();
  std::vector<uint8_t> wrong_id = bytes;
  wrong_id[8] = 'X';  // after the size prefix and the root offset
  EXPECT_EQ(load_error(wrong_id), ErrorCode::invalid_plan);
  std::vector<uint8_t> bad_root = bytes;
  bad_root[4] = 0xff, bad_root[5] = 0xff, bad_root[6] = 0xff, bad_root[7] = 0x7f;
  EXPECT_EQ(load_error(bad_root), ErrorCode::invalid_plan);
  // Flipping bytes anywhere either still verifies or is rejected: never a crash.
  int rejected = 0;
  for (std::size_t at = 12; at < bytes.size(); at += bytes.size() / 97) {
    std::vector<uint8_t> c = bytes;
    c[at] ^= 0xa5;
    const ErrorCode code = load_error(c);
    EXPECT_TRUE(code == ErrorCode::invalid_plan || code == ErrorCode::internal);
    rejected += code == ErrorCode::invalid_plan;
  }
  EXPECT_GT(rejected, 0);
}

TEST(PlanFile, SchemaVersionMismatchIsRejected) {
  std::unique_ptr<fb::PlanT> plan = load_plan_bytes(dronet_plan(), "p").unpack();
  plan->schema_version = kPlanSchemaVersion + 1;
  const std::vector<uint8_t> bytes = pack_plan(*plan);
  try {
    load_plan_bytes(bytes, "v2.wplan");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_plan);
    EXPECT_NE(std::string(e.what()).find("schema version 2"), std::string::npos) << e.what();
  }
}

TEST(PlanFile, MissingFileIsAnIoError) {
  try {
    load_plan_file("/nonexistent/plan.wplan");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::io);
  }
}

}  // namespace
}  // namespace wren::backend
