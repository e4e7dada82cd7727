#include "wren/evaluation/float_reference.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "wren/base/error.h"
#include "wren/frontend/float_model.h"

namespace wren::evaluation {

struct OpenCvReference::Impl {
  std::filesystem::path path;
  cv::dnn::Net net;
  frontend::FloatModelIo io;  // the head names and the input size
};

OpenCvReference::OpenCvReference(const std::filesystem::path& model)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = model;
  impl_->io = frontend::float_model_io(model);
  if (impl_->io.steering_value.empty()) {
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

frontend::HeadValues OpenCvReference::run(const formats::GrayImage& image, double input_scale) {
  const ir::Shape s = impl_->io.input;
  if (image.width != s.w || image.height != s.h) {
    fail(ErrorCode::invalid_data, "{}: image is {}x{}, the model takes {}x{}", impl_->path.string(),
         image.width, image.height, s.w, s.h);
  }
  const std::vector<float> x = frontend::normalised_input(image, input_scale);
  const int dims[4] = {1, 1, s.h, s.w};
  cv::Mat blob(4, dims, CV_32F, const_cast<float*>(x.data()));
  std::vector<cv::Mat> outs;
  try {
    impl_->net.setInput(blob);
    impl_->net.forward(
        outs, std::vector<cv::String>{impl_->io.steering_value, impl_->io.collision_value});
  } catch (const cv::Exception& e) {
    fail(ErrorCode::invalid_model, "{}: OpenCV DNN failed to run the model: {}",
         impl_->path.string(), e.what());
  }
  if (outs.size() != 2 || outs[0].total() != 1 || outs[1].total() != 1) {
    fail(ErrorCode::invalid_model,
         "{}: OpenCV DNN gave heads of {} and {} values, expected one each", impl_->path.string(),
         outs.empty() ? 0 : outs[0].total(), outs.size() < 2 ? 0 : outs[1].total());
  }
  return frontend::HeadValues{outs[0].ptr<float>()[0], outs[1].ptr<float>()[0]};
}

}  // namespace wren::evaluation
