#include "wren/evaluation/layer_checks.h"

#include "wren/evaluation/golden_stages.h"

namespace wren::evaluation {

std::vector<LayerCheck> check_layers(const ir::Graph& graph, const ir::TensorData& input,
                                     const std::vector<ir::TensorData>& stored,
                                     const std::filesystem::path& dir,
                                     const std::filesystem::path& input_file) {
  std::vector<std::string> names;
  std::vector<bool> has_stage;
  for (const ir::Op& op : graph.ops) {
    names.push_back(op.name);
    has_stage.push_back(has_golden_stage(op.params));
  }
  const std::vector<LayerGoldens> goldens = read_staged_goldens(dir, names, has_stage, input_file);
  // Each tensor's stored value: the inputs of a stage.
  std::vector<const ir::TensorData*> value_of(graph.tensors.size(), nullptr);
  value_of[static_cast<std::size_t>(graph.input)] = &input;
  for (std::size_t i = 0; i < graph.ops.size(); ++i)
    value_of[static_cast<std::size_t>(graph.ops[i].output)] = &stored[i];

  std::vector<LayerCheck> checks;
  const auto add_check = [&](LayerCheck c) {
    c.comparison = compare_with_golden(c.actual, c.expected);
    checks.push_back(std::move(c));
  };
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    const ir::Op& op = graph.ops[i];
    if (goldens[i].stage) {
      const ir::TensorData& in1 = *value_of[static_cast<std::size_t>(op.inputs[0])];
      const ir::TensorData& in2 = *value_of[static_cast<std::size_t>(op.inputs[1])];
      add_check({i,
                 true,
                 op.name + " (sum)",
                 "add stage",
                 add_stage_value(op.add(), in1, in2),
                 *goldens[i].stage,
                 {}});
    }
    // Golden files hold logical values: a wide add's copies are summed.
    add_check({i,
               false,
               op.name,
               ir::op_type_name(op.type),
               sum_copies(stored[i], graph.tensor(op.output).copies),
               goldens[i].output,
               {}});
  }
  return checks;
}

}  // namespace wren::evaluation
