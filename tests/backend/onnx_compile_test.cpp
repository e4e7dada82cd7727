// The real PULP-Dronet models (../shared/models, through wren::find_data)
// compile, and their plans pass the independent validator at several L1
// budgets. Fails, not skips, when the data is absent.
#include <gtest/gtest.h>

#include "plan_validator.h"
#include "wren/backend/compile.h"
#include "wren/backend/report.h"
#include "wren/base/data_path.h"
#include "wren/frontend/import.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

struct Case {
  const char* model;
  uint32_t budget;
};

class RealModel : public ::testing::TestWithParam<Case> {};

TEST_P(RealModel, CompilesToAValidPlan) {
  const frontend::ImportedModel imported = frontend::import_onnx(find_data(GetParam().model));
  const ir::Graph& g = imported.graph;
  Target t = load_default_target();
  set_l1_budget(t, GetParam().budget);
  const LoadedPlan plan =
      load_plan_bytes(compile_graph(g, t, imported.heads).plan_bytes, GetParam().model);
  std::string problems;
  for (const auto& p : testing::validate_plan(*plan.plan())) problems += p + "\n";
  EXPECT_TRUE(problems.empty()) << problems;
  const Report r = make_report(*plan.plan());
  EXPECT_EQ(r.total.macs, static_cast<uint64_t>(g.macs()));
  EXPECT_EQ(r.total.cycles, plan->total_cycles());
  EXPECT_EQ(r.layers.size(), g.ops.size());
}

INSTANTIATE_TEST_SUITE_P(
    Dronet, RealModel,
    ::testing::Values(Case{"models/nemo-dronet/model_int.onnx", 36700},
                      Case{"models/nemo-dronet/model_int.onnx", 20000},
                      Case{"models/quantlab-dronet-v3/DRONETV3_ql_integerized.onnx", 36700},
                      Case{"models/quantlab-dronet-v3/DRONETV3_ql_integerized.onnx", 20000}));

}  // namespace
}  // namespace wren::backend
