// A float ONNX model run by wren's own Eigen float executor (the one the
// quantizer calibrates with), its per-layer activations named as the
// quantized graph's ops (a conv op's activation is its output after the
// folded BatchNormalization and the Clip).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "wren/formats/image.h"
#include "wren/frontend/heads.h"
#include "wren/ir/ir.h"

namespace wren::frontend {

// Normalised network input (pixel * input_scale), row-major (= HWC, 1 channel).
std::vector<float> normalised_input(const formats::GrayImage& image, double input_scale);

// What another float engine needs to run the same model: the input's shape
// and the ONNX value names of the two heads (empty when the model has none).
struct FloatModelIo {
  ir::Shape input;
  std::string steering_value, collision_value;
};
FloatModelIo float_model_io(const std::filesystem::path& model);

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
