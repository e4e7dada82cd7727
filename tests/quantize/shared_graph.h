// The quantized PULP-Dronet v2 graph, built once per test executable with the
// default options (estimator `percentile`) from the calibration images.
#pragma once

#include "test_data.h"
#include "wren/frontend/quantize.h"

namespace wren::test {

inline const frontend::QuantizeResult& quantized_dronet() {
  static const frontend::QuantizeResult result = [] {
    frontend::QuantizeOptions o;
    o.calibration = {calibration_dir()};
    return frontend::quantize_onnx_detailed(float_model(), o);
  }();
  return result;
}

}  // namespace wren::test
