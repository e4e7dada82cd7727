// `wren report` shows the perception chain of a plan: every post node, in
// chain order, with its stored parameters, in the table and in JSON.
#include "wren/backend/report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "postproc_support.h"
#include "wren/perception/local_perception.h"

namespace wren::postproc_test {
namespace {

LoadedPlan packed(const fb::PlanT& plan) {
  return load_plan_bytes(pack_plan(plan), "report-test");
}

TEST(PostNodeReport, TableAndJsonListTheChainWithItsParameters) {
  perception::PerceptionParams params;
  params.mode = perception::PerceptionMode::local;
  params.local.sigma = 1.75;
  params.local.kernel_q15 = perception::gaussian_kernel_q15(1.75f);
  params.fusion.eta = 0.125;
  const LoadedPlan plan = packed(*plan_with_post_nodes(params));
  const backend::Report r = backend::make_report(*plan.plan());

  const std::vector<std::string> kinds = {"crop",   "decode",  "local_perception",
                                          "fusion", "control", "filter"};
  ASSERT_EQ(r.post_nodes.size(), kinds.size());
  for (size_t i = 0; i < kinds.size(); ++i) EXPECT_EQ(r.post_nodes[i].kind, kinds[i]);
  EXPECT_EQ(r.post_mode, "local");

  const auto j = nlohmann::json::parse(backend::format_report_json(r));
  EXPECT_EQ(j.at("post_mode"), "local");
  ASSERT_EQ(j.at("post_nodes").size(), kinds.size());
  EXPECT_EQ(j["post_nodes"][2]["kind"], "local_perception");
  EXPECT_NE(j["post_nodes"][2]["parameters"].get<std::string>().find("sigma 1.75"),
            std::string::npos);
  EXPECT_NE(j["post_nodes"][3]["parameters"].get<std::string>().find("eta 0.125"),
            std::string::npos);

  const std::string table = backend::format_report_table(r);
  EXPECT_NE(table.find("post nodes (default mode local):"), std::string::npos);
  EXPECT_NE(table.find("sigma 1.75"), std::string::npos);
}

TEST(PostNodeReport, APlanWithoutPostNodesHasAnEmptyChain) {
  fb::PlanT plan;
  plan.schema_version = kPlanSchemaVersion;
  const backend::Report r = backend::make_report(*packed(plan).plan());
  EXPECT_TRUE(r.post_nodes.empty());
  const auto j = nlohmann::json::parse(backend::format_report_json(r));
  EXPECT_EQ(j.at("post_mode"), "");
  EXPECT_TRUE(j.at("post_nodes").empty());
  EXPECT_EQ(backend::format_report_table(r).find("post nodes"), std::string::npos);
}

}  // namespace
}  // namespace wren::postproc_test
