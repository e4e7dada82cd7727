#include "wren/backend/post_nodes.h"

#include <memory>
#include <string>

#include "wren/perception/parameters.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

namespace p = perception;
namespace pp = perception::parameters;

std::unique_ptr<fb::PostNodeT> make_node(std::string_view kind) {
  auto node = std::make_unique<fb::PostNodeT>();
  node->name = std::string(kind);
  node->kind = std::string(kind);
  return node;
}

}  // namespace

void append_post_nodes(fb::PlanT& plan, const p::PerceptionParams& params,
                       std::string_view fusion_table_source) {
  p::validate_perception(params);
  plan.post_nodes.clear();
  pp::for_each_node([&](const auto& desc) {
    auto node = make_node(desc.kind);
    auto& table = desc.plan_get(*node);
    table = std::make_unique<typename std::remove_reference_t<decltype(table)>::element_type>();
    pp::to_plan(desc.fields, desc.get(params), *table);
    plan.post_nodes.push_back(std::move(node));
  });
  // The wiring to the network, and the table file (for the report only).
  for (auto& node : plan.post_nodes) {
    if (node->kind == pp::kCrop.kind) node->outputs = {plan.input};   // writes the network input
    if (node->kind == pp::kDecode.kind) node->inputs = plan.outputs;  // reads its outputs
    if (node->fusion) node->fusion->table_source = std::string(fusion_table_source);
  }
  plan.post_mode = static_cast<fb::PerceptionMode>(params.mode);
}

std::vector<uint8_t> with_post_nodes(std::span<const uint8_t> plan_bytes,
                                     const p::PerceptionParams& params,
                                     std::string_view fusion_table_source) {
  const fb::Plan* plan = verify_plan(plan_bytes, "compiled plan");
  std::unique_ptr<fb::PlanT> native(plan->UnPack());
  append_post_nodes(*native, params, fusion_table_source);
  return pack_plan(*native);
}

std::vector<PostNodeSummary> summarize_post_nodes(const fb::Plan& plan) {
  std::vector<PostNodeSummary> out;
  if (plan.post_nodes() == nullptr) return out;
  for (const fb::PostNode* n : *plan.post_nodes()) {
    const std::unique_ptr<fb::PostNodeT> node(n->UnPack());
    // The first params table the node carries, read as stored.
    std::string parameters;
    pp::for_each_node([&](const auto& desc) {
      const auto& table = desc.plan_get(*node);
      if (!parameters.empty() || table == nullptr) return;
      p::PerceptionParams stored;
      (void)pp::from_plan(desc.fields, *table, desc.get(stored));
      parameters =
          pp::node_summary(desc.kind, stored, node->fusion ? node->fusion->table_source : "");
    });
    out.push_back(
        {n->kind() ? n->kind()->str() : "?", parameters.empty() ? "no parameters" : parameters});
  }
  return out;
}

}  // namespace wren::backend
