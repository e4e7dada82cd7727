// The plan's post-processing nodes (backend/post_nodes.h) read back into the
// perception structs and run after the CNN: camera crop before the network,
// then decode of its raw int32 outputs, ToF local perception, fusion, speed
// and yaw laws, low-pass and brake (perception/perceive.h), in a mode chosen
// per call, so one plan runs fused, global-only or local-only perception.
//
// Binding validates everything once: a missing node, kind, params table or
// field, a kernel that is not 25 weights, a fusion table with out-of-range
// cells, or any parameter perception/ rejects is Error(invalid_plan) naming
// the plan and the node.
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
#include "wren/schema/plan_generated.h"

namespace wren::runtime {

// The perception parameters stored in `plan` (mode = Plan.post_mode).
// Throws Error(invalid_plan) as described above; `source` names the plan.
perception::PerceptionParams read_post_nodes(const fb::Plan& plan, const std::string& source);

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
