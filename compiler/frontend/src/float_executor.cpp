#include "float_executor.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "float_im2col.h"
#include "wren/base/error.h"

namespace wren::frontend {

namespace {

void clamp_all(std::vector<float>& v, double lo, double hi) {
  const float l = std::isinf(lo) ? -std::numeric_limits<float>::infinity() : static_cast<float>(lo);
  const float h = std::isinf(hi) ? std::numeric_limits<float>::infinity() : static_cast<float>(hi);
  for (float& x : v) x = std::min(std::max(x, l), h);
}

std::vector<float> conv(const FloatOp& op, const std::vector<float>& w,
                        const std::vector<float>& in) {
  const auto& p = op.conv;
  const int ig = p.in_c_per_group(), og = p.out_c_per_group();
  const int k = p.k_h * p.k_w * ig;
  const int pixels = p.out_h * p.out_w;
  std::vector<float> out(static_cast<std::size_t>(pixels) * p.out_c);
  for (int g = 0; g < p.groups; ++g) {
    const FloatRowMatrix cols = im2col(p, in, g);
    Eigen::Map<const FloatRowMatrix> wm(w.data() + static_cast<std::size_t>(g) * og * k, og, k);
    const FloatRowMatrix r = cols * wm.transpose();  // [pixels][og]
    for (int px = 0; px < pixels; ++px)
      for (int o = 0; o < og; ++o) {
        const int oc = g * og + o;
        out[static_cast<std::size_t>(px) * p.out_c + oc] =
            r(px, o) + static_cast<float>(op.bias[static_cast<std::size_t>(oc)]);
      }
  }
  return out;
}

std::vector<float> maxpool(const FloatOp& op, const std::vector<float>& in) {
  const auto& p = op.pool;
  std::vector<float> out(static_cast<std::size_t>(p.out_h) * p.out_w * p.c);
  for (int y = 0; y < p.out_h; ++y)
    for (int x = 0; x < p.out_w; ++x)
      for (int c = 0; c < p.c; ++c) {
        float m = -std::numeric_limits<float>::infinity();
        for (int ky = 0; ky < p.k_h; ++ky) {
          const int iy = y * p.stride_h + ky - p.pad_top;
          if (iy < 0 || iy >= p.in_h) continue;
          for (int kx = 0; kx < p.k_w; ++kx) {
            const int ix = x * p.stride_w + kx - p.pad_left;
            if (ix < 0 || ix >= p.in_w) continue;
            m = std::max(m, in[(static_cast<std::size_t>(iy) * p.in_w + ix) * p.c + c]);
          }
        }
        out[(static_cast<std::size_t>(y) * p.out_w + x) * p.c + c] = m;
      }
  return out;
}

}  // namespace

FloatExecutor::FloatExecutor(const FloatGraph& graph) : graph_(graph) {
  for (const FloatOp& op : graph_.ops) {
    weights_.emplace_back(op.weights.begin(), op.weights.end());
  }
}

std::vector<std::vector<float>> FloatExecutor::run(std::span<const float> input) const {
  const FloatTensor& in_t = graph_.tensor(graph_.input);
  if (static_cast<long long>(input.size()) != in_t.shape.elements()) {
    fail(ErrorCode::invalid_data, "float model '{}': input has {} values, expected {}", graph_.name,
         input.size(), in_t.shape.elements());
  }
  std::vector<const std::vector<float>*> value(graph_.tensors.size(), nullptr);
  const std::vector<float> input_copy(input.begin(), input.end());
  value[static_cast<std::size_t>(graph_.input)] = &input_copy;
  std::vector<std::vector<float>> outputs;
  outputs.reserve(graph_.ops.size());
  for (std::size_t i = 0; i < graph_.ops.size(); ++i) {
    const FloatOp& op = graph_.ops[i];
    auto in = [&](std::size_t k) -> const std::vector<float>& {
      const auto* v = value.at(static_cast<std::size_t>(op.inputs.at(k)));
      WREN_ASSERT(v != nullptr);
      return *v;
    };
    std::vector<float> out;
    switch (op.type) {
      case FloatOpType::conv: out = conv(op, weights_[i], in(0)); break;
      case FloatOpType::batchnorm: {
        out = in(0);
        const std::size_t c = op.bn_scale.size();
        for (std::size_t j = 0; j < out.size(); ++j) {
          out[j] = static_cast<float>(out[j] * op.bn_scale[j % c] + op.bn_shift[j % c]);
        }
        break;
      }
      case FloatOpType::maxpool: out = maxpool(op, in(0)); break;
      case FloatOpType::add: {
        const auto& a = in(0);
        const auto& b = in(1);
        out.resize(a.size());
        for (std::size_t j = 0; j < a.size(); ++j) out[j] = a[j] + b[j];
        break;
      }
      case FloatOpType::linear: {
        Eigen::Map<const FloatRowMatrix> wm(weights_[i].data(), op.out_features, op.in_features);
        Eigen::Map<const Eigen::VectorXf> x(in(0).data(), op.in_features);
        const Eigen::VectorXf y = wm * x;
        out.resize(static_cast<std::size_t>(op.out_features));
        for (int o = 0; o < op.out_features; ++o) {
          out[static_cast<std::size_t>(o)] =
              y(o) + static_cast<float>(op.bias[static_cast<std::size_t>(o)]);
        }
        break;
      }
    }
    clamp_all(out, op.lo, op.hi);
    outputs.push_back(std::move(out));
    value[static_cast<std::size_t>(op.output)] = &outputs.back();
  }
  return outputs;
}

HeadValues float_heads(const FloatGraph& graph, const std::vector<std::vector<float>>& layers) {
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    if (graph.ops[i].output != graph.output) continue;
    const auto& raw = layers.at(i);
    HeadValues h;
    h.steering = raw.at(static_cast<std::size_t>(graph.heads.steering_index));
    const double c = raw.at(static_cast<std::size_t>(graph.heads.collision_index));
    h.collision = graph.heads.collision_sigmoid ? 1.0 / (1.0 + std::exp(-c)) : c;
    return h;
  }
  fail(ErrorCode::internal, "float model '{}': no op computes the output", graph.name);
}

}  // namespace wren::frontend
