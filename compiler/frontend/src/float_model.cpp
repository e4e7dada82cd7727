#include "wren/frontend/float_model.h"

#include "float_executor.h"
#include "float_graph.h"
#include "onnx_model.h"

namespace wren::frontend {

std::vector<float> normalised_input(const formats::GrayImage& image, double input_scale) {
  std::vector<float> x(image.pixels.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = static_cast<float>(image.pixels[i] * input_scale);
  return x;
}

FloatModelIo float_model_io(const std::filesystem::path& model) {
  const FloatGraph g = read_float_model(OnnxModel(model));
  return FloatModelIo{g.tensor(g.input).shape, g.steering_value, g.collision_value};
}

struct FloatModel::Impl {
  explicit Impl(const FloatGraph& g) : exec(g) {}
  FloatExecutor exec;
};

FloatModel::FloatModel(const std::filesystem::path& model)
    : impl_(std::make_unique<Impl>(read_float_model(OnnxModel(model)))) {}

FloatModel::~FloatModel() = default;

std::vector<std::string> FloatModel::layer_names() const {
  std::vector<std::string> names;
  for (const auto& op : impl_->exec.graph().ops) names.push_back(op.name);
  return names;
}

std::vector<std::vector<float>> FloatModel::run(const formats::GrayImage& image,
                                                double input_scale) const {
  return impl_->exec.run(normalised_input(image, input_scale));
}

HeadValues FloatModel::heads(const std::vector<std::vector<float>>& layers) const {
  return float_heads(impl_->exec.graph(), layers);
}

}  // namespace wren::frontend
