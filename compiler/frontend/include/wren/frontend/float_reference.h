// Float execution of a float ONNX model, for measuring what quantization
// cost: OpenCV DNN (cv::dnn::readNetFromONNX, independent of wren) for the
// network outputs, and wren's own Eigen float executor for the per-layer
// activations, named as the quantized graph's ops (a conv op's activation is
// its output after the folded BatchNormalization and the Clip).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "wren/formats/image.h"

namespace wren::frontend {

// The two PULP-Dronet heads in real units: raw steering, collision probability.
struct HeadValues {
  double steering = 0.0;
  double collision = 0.0;
};

// Normalised network input (pixel * input_scale), row-major (= HWC, 1 channel).
std::vector<float> normalised_input(const formats::GrayImage& image, double input_scale);

class OpenCvReference {
 public:
  // Error(invalid_model) when OpenCV cannot read the model or it has no
  // steering / collision heads.
  explicit OpenCvReference(const std::filesystem::path& model);
  ~OpenCvReference();
  OpenCvReference(const OpenCvReference&) = delete;
  OpenCvReference& operator=(const OpenCvReference&) = delete;

  HeadValues run(const formats::GrayImage& image, double input_scale);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class FloatModel {
 public:
  explicit FloatModel(const std::filesystem::path& model);
  ~FloatModel();
  FloatModel(const FloatModel&) = delete;
  FloatModel& operator=(const FloatModel&) = delete;

  // Names of the layers, in execution order (= the quantized graph's op names).
  std::vector<std::string> layer_names() const;
  // Every layer's output (HWC), in layer order.
  std::vector<std::vector<float>> run(const formats::GrayImage& image, double input_scale) const;
  // The heads read from run()'s result.
  HeadValues heads(const std::vector<std::vector<float>>& layers) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wren::frontend
