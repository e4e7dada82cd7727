#include "wren/frontend/float_reference.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "float_executor.h"
#include "float_graph.h"
#include "onnx_model.h"
#include "wren/base/error.h"

namespace wren::frontend {

std::vector<float> normalised_input(const formats::GrayImage& image, double input_scale) {
  std::vector<float> x(image.pixels.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = static_cast<float>(image.pixels[i] * input_scale);
  return x;
}

struct OpenCvReference::Impl {
  std::filesystem::path path;
  cv::dnn::Net net;
  FloatGraph graph;  // for the head names and the input size only
};

OpenCvReference::OpenCvReference(const std::filesystem::path& model)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = model;
  impl_->graph = read_float_model(OnnxModel(model));
  if (impl_->graph.steering_value.empty()) {
    fail(ErrorCode::invalid_model, "{}: no steering / collision output heads to compare",
         model.string());
  }
  try {
    impl_->net = cv::dnn::readNetFromONNX(model.string());
  } catch (const cv::Exception& e) {
    fail(ErrorCode::invalid_model, "{}: OpenCV DNN cannot read the model: {}", model.string(),
         e.what());
  }
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

OpenCvReference::~OpenCvReference() = default;

HeadValues OpenCvReference::run(const formats::GrayImage& image, double input_scale) {
  const ir::Shape s = impl_->graph.tensor(impl_->graph.input).shape;
  if (image.width != s.w || image.height != s.h) {
    fail(ErrorCode::invalid_data, "{}: image is {}x{}, the model takes {}x{}", impl_->path.string(),
         image.width, image.height, s.w, s.h);
  }
  const std::vector<float> x = normalised_input(image, input_scale);
  const int dims[4] = {1, 1, s.h, s.w};
  cv::Mat blob(4, dims, CV_32F, const_cast<float*>(x.data()));
  std::vector<cv::Mat> outs;
  try {
    impl_->net.setInput(blob);
    impl_->net.forward(
        outs, std::vector<cv::String>{impl_->graph.steering_value, impl_->graph.collision_value});
  } catch (const cv::Exception& e) {
    fail(ErrorCode::invalid_model, "{}: OpenCV DNN failed to run the model: {}",
         impl_->path.string(), e.what());
  }
  if (outs.size() != 2 || outs[0].total() != 1 || outs[1].total() != 1) {
    fail(ErrorCode::invalid_model,
         "{}: OpenCV DNN gave heads of {} and {} values, expected one each", impl_->path.string(),
         outs.empty() ? 0 : outs[0].total(), outs.size() < 2 ? 0 : outs[1].total());
  }
  return HeadValues{outs[0].ptr<float>()[0], outs[1].ptr<float>()[0]};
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
