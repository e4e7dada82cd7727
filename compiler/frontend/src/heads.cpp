#include "wren/frontend/heads.h"

#include <algorithm>
#include <cmath>

#include "wren/base/error.h"

namespace wren::frontend {

std::vector<ir::TensorData> run_quantized(const ir::Graph& graph, const formats::GrayImage& image) {
  const ir::Tensor& in = graph.tensor(graph.input);
  if (in.dtype != kernels::DType::u8 || image.width != in.shape.w || image.height != in.shape.h ||
      in.shape.c != 1) {
    fail(ErrorCode::invalid_data, "graph '{}': image is {}x{}, the input is {}x{}x{} {}",
         graph.name, image.width, image.height, in.shape.h, in.shape.w, in.shape.c,
         kernels::dtype_name(in.dtype));
  }
  ir::TensorData x = ir::TensorData::zeros(in.shape, in.dtype);
  std::transform(image.pixels.begin(), image.pixels.end(), x.bytes.begin(),
                 [](uint8_t p) { return static_cast<std::byte>(p); });
  return ir::run_reference(graph, x);
}

HeadValues quantized_heads(const ir::Graph& graph, const ir::OutputHeads& heads,
                           const std::vector<ir::TensorData>& outputs) {
  WREN_ASSERT(graph.outputs.size() == 1 && outputs.size() == graph.ops.size());
  const int out_id = graph.outputs[0];
  const ir::Tensor& t = graph.tensor(out_id);
  const double s_steer = t.scale_of(heads.steering_index);
  const double s_col = t.scale_of(heads.collision_index);
  if (!(s_steer > 0.0 && s_col > 0.0))
    fail(ErrorCode::invalid_model, "graph '{}': output '{}' has no dequantization scale",
         graph.name, t.name);
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    if (graph.ops[i].output != out_id) continue;
    const ir::TensorData& raw = outputs[i];
    HeadValues h;
    h.steering = raw.at(static_cast<std::size_t>(heads.steering_index)) * s_steer;
    const double c = raw.at(static_cast<std::size_t>(heads.collision_index)) * s_col;
    h.collision = heads.collision_sigmoid ? 1.0 / (1.0 + std::exp(-c)) : c;
    return h;
  }
  fail(ErrorCode::internal, "graph '{}': no op computes the output", graph.name);
}

}  // namespace wren::frontend
