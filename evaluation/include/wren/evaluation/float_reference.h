// The float reference of a float ONNX model for measuring what quantization
// cost: OpenCV DNN (cv::dnn::readNetFromONNX, independent of wren) for the
// network outputs. The per-layer activations come from wren's own float
// executor (wren/frontend/float_model.h).
#pragma once

#include <filesystem>
#include <memory>

#include "wren/formats/image.h"
#include "wren/frontend/heads.h"

namespace wren::evaluation {

class OpenCvReference {
 public:
  // Error(invalid_model) when OpenCV cannot read the model or it has no
  // steering / collision heads.
  explicit OpenCvReference(const std::filesystem::path& model);
  ~OpenCvReference();
  OpenCvReference(const OpenCvReference&) = delete;
  OpenCvReference& operator=(const OpenCvReference&) = delete;

  frontend::HeadValues run(const formats::GrayImage& image, double input_scale);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wren::evaluation
