// Random PULP-Dronet-like networks in either dialect, built as ONNX in the
// test: strided 5x5 conv, max pooling, depthwise and grouped convs, residual
// blocks with asymmetric padding, a grouped 3x1 conv with stride (2, 1),
// flatten + fully connected, and the Gather / Sigmoid heads.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "onnx_builder.h"

namespace wren::test {

enum class TestDialect { nemo, quantlab };

struct NetSpec {
  TestDialect dialect = TestDialect::nemo;
  int c = 3, h = 37, w = 41;
  unsigned seed = 1;
  bool heads = true;  // Flatten + FC + heads; else the net ends in an activation
};

class SyntheticNet {
 public:
  explicit SyntheticNet(const NetSpec& spec) : spec_(spec), rng_(spec.seed) { build(); }

  OnnxBuilder& builder() { return b_; }
  const std::string& input_name() const { return input_; }

 private:
  using Dims = std::vector<int64_t>;
  struct Act {
    std::string name;
    Dims dims;  // NCHW
  };

  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

  std::vector<float> random_weights(std::size_t n) {
    std::vector<float> w(n);
    for (float& x : w) x = static_cast<float>(uniform(-20, 20));
    return w;
  }

  // Requantization chain after an accumulator with `window` products per output.
  std::string requant(const std::string& acc, int channels, int window) {
    // Typical |acc| of u8 inputs (mean ~100) times int8 weights (|w| ~ 12).
    const double acc_typ = 100.0 * 12.0 * std::sqrt(static_cast<double>(window));
    if (spec_.dialect == TestDialect::nemo) {
      std::vector<float> kappa(channels), lambda(channels);
      const int m = uniform(2, 9);
      const int d = static_cast<int>(std::lround(std::log2(acc_typ * 1500.0 * m / 100.0)));
      for (int c = 0; c < channels; ++c) {
        kappa[c] = static_cast<float>(uniform(1000, 2000));
        lambda[c] = static_cast<float>(std::ldexp(uniform(-80, 120), d) / m);
        lambda[c] = std::floor(lambda[c]);
      }
      auto& mk = b_.node("Mul", {b_.init_float({1, channels, 1, 1}, kappa), acc});
      auto& al = b_.node("Add", {OnnxBuilder::out(mk), b_.init_float({1, channels, 1, 1}, lambda)});
      auto& c1 = b_.node("Cast", {OnnxBuilder::out(al)});
      OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
      auto& mm = b_.node("Mul", {OnnxBuilder::out(c1), b_.const_int64({1}, {m})});
      auto& dv = b_.node("Div", {OnnxBuilder::out(mm), b_.const_int64({}, {int64_t{1} << d})});
      auto& c2 = b_.node("Cast", {OnnxBuilder::out(dv)});
      OnnxBuilder::attr(c2, "to", int64_t{onnx::TensorProto::INT64});
      auto& c3 = b_.node("Cast", {OnnxBuilder::out(c2)});
      OnnxBuilder::attr(c3, "to", int64_t{onnx::TensorProto::FLOAT});
      auto& cl = b_.node("Clip", {OnnxBuilder::out(c3)});
      OnnxBuilder::attr_f(cl, "min", 0.0f);
      OnnxBuilder::attr_f(cl, "max", 255.0f);
      return OnnxBuilder::out(cl);
    }
    std::vector<float> mul(channels), add(channels);
    const int s = static_cast<int>(std::lround(std::log2(acc_typ * 1500.0 / 100.0)));
    for (int c = 0; c < channels; ++c) {
      mul[c] = static_cast<float>(uniform(200, 3000));
      add[c] = std::floor(static_cast<float>(std::ldexp(uniform(-80, 120), s)));
    }
    auto& m = b_.node("Mul", {acc, b_.init_float({channels, 1, 1}, mul, /*raw=*/false)});
    auto& a = b_.node("Add", {OnnxBuilder::out(m), b_.init_float({channels, 1, 1}, add)});
    auto& dv = b_.node("Div", {OnnxBuilder::out(a), b_.const_float({}, {std::ldexp(1.0f, s)})});
    auto& fl = b_.node("Floor", {OnnxBuilder::out(dv)});
    auto& cl = b_.node("Clip", {OnnxBuilder::out(fl)});
    OnnxBuilder::attr_f(cl, "min", 0.0f);
    OnnxBuilder::attr_f(cl, "max", 255.0f);
    return OnnxBuilder::out(cl);
  }

  Act conv(const Act& x, int out_c, int kh, int kw, Dims strides, Dims pads, int group) {
    const int in_c = static_cast<int>(x.dims[1]);
    const int ig = in_c / group;
    auto& n = b_.node(
        "Conv",
        {x.name, b_.init_float({out_c, ig, kh, kw},
                               random_weights(static_cast<std::size_t>(out_c) * ig * kh * kw))});
    OnnxBuilder::attr(n, "group", int64_t{group});
    OnnxBuilder::attr(n, "kernel_shape", Dims{kh, kw});
    OnnxBuilder::attr(n, "strides", strides);
    OnnxBuilder::attr(n, "pads", pads);
    OnnxBuilder::attr(n, "dilations", Dims{1, 1});
    const int64_t oh = (x.dims[2] + pads[0] + pads[2] - kh) / strides[0] + 1;
    const int64_t ow = (x.dims[3] + pads[1] + pads[3] - kw) / strides[1] + 1;
    return {requant(OnnxBuilder::out(n), out_c, kh * kw * ig), {1, out_c, oh, ow}};
  }

  Act residual(const Act& x1, const Act& x2, bool last) {
    if (spec_.dialect == TestDialect::quantlab) {
      auto& n = b_.node("Add", {x1.name, x2.name});
      const int64_t half = int64_t{1} << 18;
      OnnxBuilder::attr(n, "in1_rq", int64_t{1});
      OnnxBuilder::attr(n, "in1_mul", half + uniform(-30000, 30000));
      OnnxBuilder::attr(n, "in1_add", half);
      OnnxBuilder::attr(n, "in1_shift", int64_t{19});
      OnnxBuilder::attr(n, "in1_n_levels", int64_t{256});
      OnnxBuilder::attr(n, "in2_rq", int64_t{last ? 0 : 1});
      OnnxBuilder::attr(n, "in2_mul", half + uniform(-30000, 30000));
      OnnxBuilder::attr(n, "in2_add", half);
      OnnxBuilder::attr(n, "in2_shift", int64_t{19});
      OnnxBuilder::attr(n, "in2_n_levels", int64_t{256});
      OnnxBuilder::attr(n, "out_rq", int64_t{last ? 1 : 0});
      OnnxBuilder::attr(n, "out_mul", int64_t{uniform(3, 7)});
      OnnxBuilder::attr(n, "out_add", int64_t{4});
      OnnxBuilder::attr(n, "out_shift", int64_t{3});
      OnnxBuilder::attr(n, "out_n_levels", int64_t{last ? 128 : 256});
      return {OnnxBuilder::out(n), x1.dims};
    }
    // NEMO: floor((x1*a + x2*b) / c); the last block saturates through Cast/Mul/Div/Clip.
    const float f = last ? 32.0f : 16.0f;
    auto& m1 = b_.node("Mul", {x1.name, b_.const_float({}, {f})});
    auto& m2 = b_.node("Mul", {x2.name, b_.const_float({}, {f})});
    auto& a = b_.node("Add", {OnnxBuilder::out(m1), OnnxBuilder::out(m2)});
    auto& d = b_.node("Div", {OnnxBuilder::out(a), b_.const_float({}, {32.0f})});
    auto& fl = b_.node("Floor", {OnnxBuilder::out(d)});
    if (!last) return {OnnxBuilder::out(fl), x1.dims};
    auto& c1 = b_.node("Cast", {OnnxBuilder::out(fl)});
    OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
    auto& mm = b_.node("Mul", {OnnxBuilder::out(c1), b_.const_int64({1}, {32})});
    auto& dv = b_.node("Div", {OnnxBuilder::out(mm), b_.const_int64({1}, {32})});
    auto& c2 = b_.node("Cast", {OnnxBuilder::out(dv)});
    OnnxBuilder::attr(c2, "to", int64_t{onnx::TensorProto::FLOAT});
    auto& cl = b_.node("Clip", {OnnxBuilder::out(c2)});
    OnnxBuilder::attr_f(cl, "min", 0.0f);
    OnnxBuilder::attr_f(cl, "max", 255.0f);
    return {OnnxBuilder::out(cl), x1.dims};
  }

  void build() {
    input_ = b_.input("image", {1, spec_.c, spec_.h, spec_.w});
    Act x{input_, {1, spec_.c, spec_.h, spec_.w}};
    x = conv(x, 8, 5, 5, {2, 2}, {2, 2, 2, 2}, 1);
    auto& pool = b_.node("MaxPool", {x.name});
    OnnxBuilder::attr(pool, "kernel_shape", Dims{2, 2});
    OnnxBuilder::attr(pool, "strides", Dims{2, 2});
    OnnxBuilder::attr(pool, "pads", Dims{0, 0, 0, 0});
    x = {OnnxBuilder::out(pool), {1, 8, x.dims[2] / 2, x.dims[3] / 2}};
    // Block 1: depthwise 3x3 then grouped 1x1 (groups 4) | pointwise bypass.
    Act a = conv(x, 8, 3, 3, {1, 1}, {1, 1, 1, 1}, 8);
    a = conv(a, 12, 1, 1, {1, 1}, {0, 0, 0, 0}, 4);
    Act by = conv(x, 12, 1, 1, {1, 1}, {0, 0, 0, 0}, 1);
    x = residual(a, by, false);
    // Block 2: stride 2 with asymmetric padding | strided 1x1 bypass.
    a = conv(x, 16, 3, 3, {2, 2}, {0, 0, 2, 2}, 1);
    a = conv(a, 16, 3, 3, {1, 1}, {1, 2, 1, 0}, 2);
    by = conv(x, 16, 1, 1, {2, 2}, {0, 0, 0, 0}, 1);
    x = residual(a, by, true);
    // Grouped 3x1 conv, stride (2, 1).
    x = conv(x, 8, 3, 1, {2, 1}, {1, 0, 1, 0}, 4);
    if (!spec_.heads) {
      b_.output(x.name);
      return;
    }
    auto& flat = b_.node("Flatten", {x.name});
    OnnxBuilder::attr(flat, "axis", int64_t{1});
    const int64_t features = x.dims[1] * x.dims[2] * x.dims[3];
    std::string fc;
    if (spec_.dialect == TestDialect::nemo) {
      fc = OnnxBuilder::out(b_.node(
          "MatMul",
          {OnnxBuilder::out(flat),
           b_.init_float({features, 2}, random_weights(static_cast<std::size_t>(features) * 2))}));
    } else {
      auto& g = b_.node(
          "Gemm",
          {OnnxBuilder::out(flat),
           b_.init_float({2, features}, random_weights(static_cast<std::size_t>(features) * 2)),
           b_.init_float({2}, {1234.0f, -777.0f})});
      OnnxBuilder::attr(g, "transB", int64_t{1});
      fc = OnnxBuilder::out(g);
    }
    auto& g0 = b_.node("Gather", {fc, b_.const_int64({}, {0})});
    OnnxBuilder::attr(g0, "axis", int64_t{1});
    auto& g1 = b_.node("Gather", {fc, b_.const_int64({}, {1})});
    OnnxBuilder::attr(g1, "axis", int64_t{1});
    auto& sg = b_.node("Sigmoid", {OnnxBuilder::out(g1)});
    if (spec_.dialect == TestDialect::nemo) {
      b_.output(OnnxBuilder::out(g0));
      b_.output(OnnxBuilder::out(sg));
    } else {
      auto& u0 = b_.node("Unsqueeze", {OnnxBuilder::out(g0)});
      OnnxBuilder::attr(u0, "axes", Dims{-1});
      auto& u1 = b_.node("Unsqueeze", {OnnxBuilder::out(sg)});
      OnnxBuilder::attr(u1, "axes", Dims{-1});
      auto& cc = b_.node("Concat", {OnnxBuilder::out(u0), OnnxBuilder::out(u1)});
      OnnxBuilder::attr(cc, "axis", int64_t{-1});
      b_.output(OnnxBuilder::out(cc));
    }
  }

  NetSpec spec_;
  std::mt19937 rng_;
  OnnxBuilder b_{9};
  std::string input_;
};

}  // namespace wren::test
