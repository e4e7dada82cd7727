// The plan's post-processing nodes (backend/post_nodes.h) read back into the
// perception structs and run after the CNN: camera crop before the network,
// then decode of its raw int32 outputs, ToF local perception, fusion, speed
// and yaw laws, low-pass and brake (perception/perceive.h), in a mode chosen
// per call, so one plan runs fused, global-only or local-only perception.
//
// Binding validates everything once: a missing node, kind, params table or
// sub-table, a kernel that is not 25 weights, a fusion table with
// out-of-range cells, a field outside its range (perception/parameters.h),
// or any relation perception/ rejects is Error(invalid_plan) naming the plan,
// the node and the field.
//
//   runtime::PostProcess post(*plan.plan(), "net.wplan");
//   post.crop(camera, 324, 244, network_input);
//   perception::PerceptionState state;  // one per flight
//   auto out = post.run(raw_outputs, &tof_frame, post.default_mode(), state);
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "wren/perception/perceive.h"
#include "wren/runtime/plan_binding.h"
#include "wren/schema/plan_generated.h"

namespace wren::runtime {

// Whether the plan carries perception post nodes (wren compile with a manifest).
bool has_post_nodes(const fb::Plan& plan);

// The perception parameters stored in `plan` (mode = Plan.post_mode).
// Throws Error(invalid_plan) as described above; `source` names the plan.
perception::PerceptionParams read_post_nodes(const fb::Plan& plan, const std::string& source);

// What a model manifest given by the caller (formats::ModelManifest) says
// about perception: its parameters, and whether it states the output quantum.
struct ManifestPerception {
  perception::PerceptionParams params;
  bool has_quantum = false;  // ModelManifest::output_quantum is set
  std::string source;        // the manifest's path
};

struct ResolvedPerception {
  perception::PerceptionParams params;  // validated
  std::string params_source;            // the manifest's path, "plan" or "default"
  std::string quantum_source;  // the manifest's path, "plan", "plan output scale" or "default"
};

// The perception parameters `wren run`, `wren replay` and `wren accuracy`
// use for `plan` (`bound` is its binding), with one precedence:
//   parameters  a manifest given by the caller > the plan's post nodes >
//               the defaults of perception/*.h;
//   quantum     (decode.quantum with decode.collision_quantum, one pair from
//               one source) the manifest's when it states one > the plan's
//               post nodes > the plan's output-tensor scales (float_ptq) >
//               perception::kDefaultOutputQuantum;
//   heads       (decode steering/collision index and sigmoid) the plan's
//               post nodes > the plan's output heads (Plan.heads); never the
//               manifest: they describe the compiled network.
// The manifest wins over the post nodes because giving it is an explicit
// request for other parameters than the plan's (try a table or a quantum
// without recompiling); until this function, `run` let the plan win and
// `replay` the manifest. The heads are what both commands used whenever a
// manifest was given to a plan without post nodes.
// Error(invalid_plan) for bad post nodes (read_post_nodes), Error(invalid_config)
// naming `manifest->source` when the resolved parameters are invalid.
ResolvedPerception resolve_perception(const fb::Plan& plan, const BoundPlan& bound,
                                      const std::string& source,
                                      const ManifestPerception* manifest);

class PostProcess {
 public:
  PostProcess(const fb::Plan& plan, const std::string& source)
      : params_(read_post_nodes(plan, source)) {}

  const perception::PerceptionParams& params() const { return params_; }
  perception::PerceptionMode default_mode() const { return params_.mode; }

  // The crop node: a camera-size frame cut to the network input, or a frame
  // already of the network input size copied (Error(invalid_data) otherwise).
  void crop(std::span<const uint8_t> pixels, int32_t width, int32_t height,
            std::span<uint8_t> out) const {
    perception::crop_camera_frame(pixels, width, height, params_.crop, out);
  }

  // The decode node alone.
  perception::CnnOutputs decode(std::span<const int32_t> raw_outputs) const {
    return perception::decode_outputs(raw_outputs, params_.decode);
  }

  // Decode, then the rest of the chain in `mode`. `tof` may be null only in
  // global mode (Error(invalid_data)).
  perception::PerceptionOutput run(std::span<const int32_t> raw_outputs,
                                   const perception::ToFFrame* tof, perception::PerceptionMode mode,
                                   perception::PerceptionState& state) const;

 private:
  perception::PerceptionParams params_;
};

}  // namespace wren::runtime
