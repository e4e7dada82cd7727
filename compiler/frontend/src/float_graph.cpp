#include "float_graph.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "wren/base/error.h"

namespace wren::frontend {

namespace {

class FloatReader {
 public:
  FloatReader(const OnnxModel& m, const FloatReadOptions& o) : m_(m), options_(o) {}

  FloatGraph run() {
    g_.name = m_.path().stem().string();
    read_input();
    for (int i = 0; i < m_.node_count(); ++i) read_node(i);
    finish_heads();
    return std::move(g_);
  }

 private:
  template <typename... Args>
  [[noreturn]] void fail_at(int node, fmt::format_string<Args...> f, Args&&... args) {
    fail(ErrorCode::invalid_model, "{}: node {}: {}", m_.path().string(), m_.node_label(node),
         fmt::format(f, std::forward<Args>(args)...));
  }

  std::string node_name(int i) const {
    const auto& n = m_.node(i);
    return n.name().empty() ? fmt::format("{}_{}", n.op_type(), i) : n.name();
  }

  void read_input() {
    const auto& in = m_.input();
    const auto& dims = in.type().tensor_type().shape().dim();
    std::vector<int64_t> d;
    for (const auto& x : dims) d.push_back(x.has_dim_value() ? x.dim_value() : -1);
    if (d.size() != 4 || d[0] != 1 || d[1] < 1 || d[2] < 1 || d[3] < 1) {
      fail(ErrorCode::invalid_model, "{}: input '{}' has shape {}, expected [1, C, H, W]",
           m_.path().string(), in.name(), dims_text(d));
    }
    FloatTensor t{in.name(),
                  ir::Shape{static_cast<int>(d[2]), static_cast<int>(d[3]), static_cast<int>(d[1])},
                  false};
    g_.input = add_tensor(std::move(t));
    act_[in.name()] = g_.input;
  }

  int add_tensor(FloatTensor t) {
    g_.tensors.push_back(std::move(t));
    return static_cast<int>(g_.tensors.size()) - 1;
  }

  int activation(int node, const std::string& value) {
    auto it = act_.find(value);
    if (it == act_.end()) fail_at(node, "input '{}' is not an activation computed before", value);
    return it->second;
  }

  const ConstTensor& constant(int node, const std::string& value, const std::string& what) {
    const ConstTensor* c = m_.constant(value);
    if (c == nullptr) fail_at(node, "{} '{}' must be a constant", what, value);
    return *c;
  }

  // The op that produced `value` when a post-op (BN, Clip) may be fused into
  // it: it must be the last op, and `value` its output, used only once.
  FloatOp* fusable_producer(int node, const std::string& value) {
    const int t = activation(node, value);
    if (g_.ops.empty() || g_.ops.back().output != t) return nullptr;
    if (m_.consumers(value).size() != 1 || m_.is_graph_output(value)) return nullptr;
    return &g_.ops.back();
  }

  void read_node(int i) {
    const auto& n = m_.node(i);
    const std::string& op = n.op_type();
    if (op == "Constant") return;
    if (op == "Conv") return read_conv(i);
    if (op == "BatchNormalization") return read_batchnorm(i);
    if (op == "Clip" || op == "Relu") return read_clamp(i);
    if (op == "MaxPool") return read_maxpool(i);
    if (op == "Add") return read_add(i);
    if (op == "Flatten") return read_flatten(i);
    if (op == "Gemm" || op == "MatMul") return read_linear(i);
    if (op == "Gather") return read_gather(i);
    if (op == "Sigmoid") return read_sigmoid(i);
    if (op == "Identity" || op == "Dropout") {
      act_[n.output(0)] = activation(i, n.input(0));
      return;
    }
    fail_at(i,
            "unsupported operator {} in a float model (supported: Conv, BatchNormalization, Clip, "
            "Relu, MaxPool, Add, Flatten, Gemm, MatMul, Gather, Sigmoid)",
            op);
  }

  void read_conv(int i) {
    const auto& n = m_.node(i);
    if (n.input_size() < 2) fail_at(i, "Conv needs a weight input");
    const int in_id = activation(i, n.input(0));
    const ir::Shape in = g_.tensor(in_id).shape;
    const ConstTensor& w = constant(i, n.input(1), "weight");
    if (w.dims.size() != 4)
      fail_at(i, "weight has shape {}, expected [O, I, kH, kW]", dims_text(w.dims));
    const int o = static_cast<int>(w.dims[0]), ig = static_cast<int>(w.dims[1]);
    const int kh = static_cast<int>(w.dims[2]), kw = static_cast<int>(w.dims[3]);
    const int groups = static_cast<int>(OnnxModel::attr_int(n, "group", 1));
    if (OnnxModel::attr_string(n, "auto_pad", "NOTSET") != "NOTSET")
      fail_at(i, "auto_pad is not supported");
    for (int64_t d : OnnxModel::attr_ints(n, "dilations", {1, 1})) {
      if (d != 1) fail_at(i, "dilation {} is not supported (only 1)", d);
    }
    const auto strides = OnnxModel::attr_ints(n, "strides", {1, 1});
    const auto pads = OnnxModel::attr_ints(n, "pads", {0, 0, 0, 0});
    if (strides.size() != 2 || pads.size() != 4) fail_at(i, "expected 2-D strides and 4 pads");
    if (groups < 1 || in.c != ig * groups || o % groups != 0) {
      fail_at(i, "weight {} with group {} does not fit an input of {} channels", dims_text(w.dims),
              groups, in.c);
    }
    FloatOp f;
    f.name = node_name(i);
    f.type = FloatOpType::conv;
    f.inputs = {in_id};
    auto& p = f.conv;
    p.in_h = in.h, p.in_w = in.w, p.in_c = in.c;
    p.out_c = o, p.k_h = kh, p.k_w = kw, p.groups = groups;
    p.stride_h = static_cast<int>(strides[0]), p.stride_w = static_cast<int>(strides[1]);
    p.pad_top = static_cast<int>(pads[0]), p.pad_left = static_cast<int>(pads[1]);
    p.pad_bottom = static_cast<int>(pads[2]), p.pad_right = static_cast<int>(pads[3]);
    if (p.stride_h < 1 || p.stride_w < 1) fail_at(i, "strides must be positive");
    p.out_h = (in.h + p.pad_top + p.pad_bottom - kh) / p.stride_h + 1;
    p.out_w = (in.w + p.pad_left + p.pad_right - kw) / p.stride_w + 1;
    if (p.out_h < 1 || p.out_w < 1) fail_at(i, "the kernel does not fit the padded input");
    // OIHW -> OHWI.
    f.weights.resize(w.size());
    for (int oc = 0; oc < o; ++oc)
      for (int ic = 0; ic < ig; ++ic)
        for (int y = 0; y < kh; ++y)
          for (int x = 0; x < kw; ++x) {
            f.weights[((static_cast<std::size_t>(oc) * kh + y) * kw + x) * ig + ic] =
                w.value(((static_cast<std::size_t>(oc) * ig + ic) * kh + y) * kw + x);
          }
    f.bias.assign(static_cast<std::size_t>(o), 0.0);
    if (n.input_size() > 2 && !n.input(2).empty()) {
      const ConstTensor& b = constant(i, n.input(2), "bias");
      if (b.size() != static_cast<std::size_t>(o))
        fail_at(i, "bias has {} values, expected {}", b.size(), o);
      for (int oc = 0; oc < o; ++oc)
        f.bias[static_cast<std::size_t>(oc)] = b.value(static_cast<std::size_t>(oc));
    }
    f.source_nodes = {n.name()};
    f.output = add_tensor(FloatTensor{n.output(0), ir::Shape{p.out_h, p.out_w, o}, false});
    act_[n.output(0)] = f.output;
    g_.ops.push_back(std::move(f));
  }

  void read_batchnorm(int i) {
    const auto& n = m_.node(i);
    if (n.input_size() != 5) fail_at(i, "BatchNormalization needs scale, bias, mean and variance");
    const int in_id = activation(i, n.input(0));
    const int c = g_.tensor(in_id).shape.c;
    std::vector<double> scale(static_cast<std::size_t>(c)), shift(static_cast<std::size_t>(c));
    const double eps = OnnxModel::attr_float(n, "epsilon", 1e-5);
    const char* what[] = {"scale", "bias", "mean", "variance"};
    const ConstTensor* v[4];
    for (int k = 0; k < 4; ++k) {
      v[k] = &constant(i, n.input(k + 1), what[k]);
      if (v[k]->size() != static_cast<std::size_t>(c)) {
        fail_at(i, "{} has {} values, expected {}", what[k], v[k]->size(), c);
      }
    }
    for (std::size_t k = 0; k < scale.size(); ++k) {
      scale[k] = v[0]->value(k) / std::sqrt(v[3]->value(k) + eps);
      shift[k] = v[1]->value(k) - v[2]->value(k) * scale[k];
    }
    FloatOp* conv = fusable_producer(i, n.input(0));
    const bool foldable = conv != nullptr && conv->type == FloatOpType::conv &&
                          std::isinf(conv->lo) && std::isinf(conv->hi);
    if (options_.fold_batchnorm) {
      if (!foldable)
        fail_at(i, "BatchNormalization must directly follow a Conv (before any Clip) to be folded");
      // w' = w * scale, b' = b * scale + shift, per output channel, in double.
      const std::size_t per_oc = conv->weights.size() / static_cast<std::size_t>(c);
      for (std::size_t oc = 0; oc < scale.size(); ++oc) {
        for (std::size_t k = 0; k < per_oc; ++k) conv->weights[oc * per_oc + k] *= scale[oc];
        conv->bias[oc] = conv->bias[oc] * scale[oc] + shift[oc];
      }
      conv->source_nodes.push_back(n.name());
      act_[n.output(0)] = conv->output;
      g_.tensors[static_cast<std::size_t>(conv->output)].name = n.output(0);
      return;
    }
    FloatOp f;
    f.name = node_name(i);
    f.type = FloatOpType::batchnorm;
    f.inputs = {in_id};
    f.bn_scale = std::move(scale);
    f.bn_shift = std::move(shift);
    f.source_nodes = {n.name()};
    f.output = add_tensor(FloatTensor{n.output(0), g_.tensor(in_id).shape, false});
    act_[n.output(0)] = f.output;
    g_.ops.push_back(std::move(f));
  }

  void read_clamp(int i) {
    const auto& n = m_.node(i);
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    if (n.op_type() == "Clip") {
      lo = OnnxModel::attr_float(n, "min", -std::numeric_limits<double>::infinity());
      hi = OnnxModel::attr_float(n, "max", std::numeric_limits<double>::infinity());
      // Opset 11+: bounds as optional inputs.
      if (n.input_size() > 1 && !n.input(1).empty()) lo = constant(i, n.input(1), "min").value(0);
      if (n.input_size() > 2 && !n.input(2).empty()) hi = constant(i, n.input(2), "max").value(0);
    }
    FloatOp* op = fusable_producer(i, n.input(0));
    if (op == nullptr || (op->type != FloatOpType::conv && op->type != FloatOpType::add &&
                          op->type != FloatOpType::batchnorm)) {
      fail_at(i, "{} must follow a Conv, BatchNormalization or Add whose only use it is",
              n.op_type());
    }
    op->lo = std::max(op->lo, lo);
    op->hi = std::min(op->hi, hi);
    if (op->lo > op->hi) fail_at(i, "empty clamp range [{}, {}]", op->lo, op->hi);
    op->source_nodes.push_back(n.name());
    auto& t = g_.tensors[static_cast<std::size_t>(op->output)];
    t.name = n.output(0);
    t.non_negative = t.non_negative || op->lo >= 0.0;
    act_[n.output(0)] = op->output;
  }

  void read_maxpool(int i) {
    const auto& n = m_.node(i);
    const int in_id = activation(i, n.input(0));
    const ir::Shape in = g_.tensor(in_id).shape;
    const auto k = OnnxModel::attr_ints(n, "kernel_shape", {});
    const auto s = OnnxModel::attr_ints(n, "strides", {1, 1});
    const auto pads = OnnxModel::attr_ints(n, "pads", {0, 0, 0, 0});
    if (k.size() != 2 || s.size() != 2 || pads.size() != 4)
      fail_at(i, "expected a 2-D kernel, strides and 4 pads");
    if (OnnxModel::attr_int(n, "ceil_mode", 0) != 0) fail_at(i, "ceil_mode = 1 is not supported");
    if (OnnxModel::attr_string(n, "auto_pad", "NOTSET") != "NOTSET")
      fail_at(i, "auto_pad is not supported");
    if (n.output_size() > 1 && !n.output(1).empty())
      fail_at(i, "the Indices output is not supported");
    FloatOp f;
    f.name = node_name(i);
    f.type = FloatOpType::maxpool;
    f.inputs = {in_id};
    auto& p = f.pool;
    p.in_h = in.h, p.in_w = in.w, p.c = in.c;
    p.k_h = static_cast<int>(k[0]), p.k_w = static_cast<int>(k[1]);
    p.stride_h = static_cast<int>(s[0]), p.stride_w = static_cast<int>(s[1]);
    p.pad_top = static_cast<int>(pads[0]), p.pad_left = static_cast<int>(pads[1]);
    p.pad_bottom = static_cast<int>(pads[2]), p.pad_right = static_cast<int>(pads[3]);
    if (p.k_h < 1 || p.k_w < 1 || p.stride_h < 1 || p.stride_w < 1)
      fail_at(i, "kernel and strides must be positive");
    p.out_h = (in.h + p.pad_top + p.pad_bottom - p.k_h) / p.stride_h + 1;
    p.out_w = (in.w + p.pad_left + p.pad_right - p.k_w) / p.stride_w + 1;
    if (p.out_h < 1 || p.out_w < 1) fail_at(i, "the kernel does not fit the padded input");
    f.source_nodes = {n.name()};
    f.output = add_tensor(
        FloatTensor{n.output(0), ir::Shape{p.out_h, p.out_w, in.c}, g_.tensor(in_id).non_negative});
    act_[n.output(0)] = f.output;
    g_.ops.push_back(std::move(f));
  }

  void read_add(int i) {
    const auto& n = m_.node(i);
    if (n.input_size() != 2) fail_at(i, "Add needs two inputs");
    const int a = activation(i, n.input(0)), b = activation(i, n.input(1));
    if (!(g_.tensor(a).shape == g_.tensor(b).shape))
      fail_at(i, "the two inputs differ in shape (no broadcasting)");
    FloatOp f;
    f.name = node_name(i);
    f.type = FloatOpType::add;
    f.inputs = {a, b};
    f.source_nodes = {n.name()};
    f.output = add_tensor(FloatTensor{n.output(0), g_.tensor(a).shape,
                                      g_.tensor(a).non_negative && g_.tensor(b).non_negative});
    act_[n.output(0)] = f.output;
    g_.ops.push_back(std::move(f));
  }

  void read_flatten(int i) {
    const auto& n = m_.node(i);
    if (OnnxModel::attr_int(n, "axis", 1) != 1) fail_at(i, "only axis = 1 is supported");
    flattened_[n.output(0)] = activation(i, n.input(0));
  }

  void read_linear(int i) {
    const auto& n = m_.node(i);
    auto it = flattened_.find(n.input(0));
    if (it == flattened_.end()) fail_at(i, "{} must take the output of a Flatten", n.op_type());
    const int in_id = it->second;
    const ir::Shape s = g_.tensor(in_id).shape;
    const int k = static_cast<int>(s.elements());
    const ConstTensor& w = constant(i, n.input(1), "weight");
    if (w.dims.size() != 2) fail_at(i, "weight has shape {}, expected 2-D", dims_text(w.dims));
    bool trans_b = false;
    double alpha = 1.0, beta = 1.0;
    if (n.op_type() == "Gemm") {
      if (OnnxModel::attr_int(n, "transA", 0) != 0) fail_at(i, "transA = 1 is not supported");
      trans_b = OnnxModel::attr_int(n, "transB", 0) != 0;
      alpha = OnnxModel::attr_float(n, "alpha", 1.0);
      beta = OnnxModel::attr_float(n, "beta", 1.0);
    }
    const int rows = static_cast<int>(trans_b ? w.dims[1] : w.dims[0]);
    const int out = static_cast<int>(trans_b ? w.dims[0] : w.dims[1]);
    if (rows != k)
      fail_at(i, "weight {} does not take the {} flattened inputs", dims_text(w.dims), k);
    FloatOp f;
    f.name = node_name(i);
    f.type = FloatOpType::linear;
    f.inputs = {in_id};
    f.in_features = k;
    f.out_features = out;
    f.weights.resize(static_cast<std::size_t>(k) * out);
    // ONNX flattens CHW; wren's activations are HWC.
    for (int o = 0; o < out; ++o)
      for (int c = 0; c < s.c; ++c)
        for (int y = 0; y < s.h; ++y)
          for (int x = 0; x < s.w; ++x) {
            const std::size_t chw = (static_cast<std::size_t>(c) * s.h + y) * s.w + x;
            const std::size_t hwc = (static_cast<std::size_t>(y) * s.w + x) * s.c + c;
            const std::size_t src = trans_b ? static_cast<std::size_t>(o) * k + chw : chw * out + o;
            f.weights[static_cast<std::size_t>(o) * k + hwc] = alpha * w.value(src);
          }
    f.bias.assign(static_cast<std::size_t>(out), 0.0);
    if (n.input_size() > 2 && !n.input(2).empty()) {
      const ConstTensor& b = constant(i, n.input(2), "bias");
      if (b.size() != static_cast<std::size_t>(out) && b.size() != 1) {
        fail_at(i, "bias has {} values, expected {}", b.size(), out);
      }
      for (int o = 0; o < out; ++o)
        f.bias[static_cast<std::size_t>(o)] =
            beta * b.value(b.size() == 1 ? 0 : static_cast<std::size_t>(o));
    }
    f.source_nodes = {m_.node(m_.producer(n.input(0))).name(), n.name()};
    f.output = add_tensor(FloatTensor{n.output(0), ir::Shape{1, 1, out}, false});
    g_.output = f.output;
    linear_value_ = n.output(0);
    act_[n.output(0)] = f.output;
    g_.ops.push_back(std::move(f));
  }

  void read_gather(int i) {
    const auto& n = m_.node(i);
    if (n.input(0) != linear_value_)
      fail_at(i, "Gather is only supported on the last Gemm's output");
    const ConstTensor& idx = constant(i, n.input(1), "index");
    if (idx.size() != 1) fail_at(i, "index must be a scalar");
    const int64_t axis = OnnxModel::attr_int(n, "axis", 0);
    if (axis != 1 && axis != -1) fail_at(i, "Gather on the linear output needs axis 1");
    const int64_t k = idx.integer(0, fmt::format("node {}: index", m_.node_label(i)));
    const int out = g_.tensor(g_.output).shape.c;
    if (k < 0 || k >= out) fail_at(i, "index {} outside [0, {})", k, out);
    heads_[n.output(0)] = Head{static_cast<int>(k), false};
  }

  void read_sigmoid(int i) {
    const auto& n = m_.node(i);
    auto it = heads_.find(n.input(0));
    if (it == heads_.end() || it->second.sigmoid)
      fail_at(i, "Sigmoid is only supported on a Gather head");
    Head h = it->second;
    h.sigmoid = true;
    heads_.erase(it);
    heads_[n.output(0)] = h;
  }

  void finish_heads() {
    if (g_.output < 0)
      fail(ErrorCode::invalid_model, "{}: no Gemm / MatMul output layer", m_.path().string());
    std::optional<Head> steering, collision;
    for (const std::string& o : m_.output_names()) {
      auto it = heads_.find(o);
      if (it == heads_.end()) {
        if (o == linear_value_) continue;
        fail(ErrorCode::invalid_model, "{}: graph output '{}' is not a head of the last Gemm",
             m_.path().string(), o);
      }
      auto& slot = it->second.sigmoid ? collision : steering;
      if (slot)
        fail(ErrorCode::invalid_model, "{}: two outputs claim the same head role",
             m_.path().string());
      slot = it->second;
      (it->second.sigmoid ? g_.collision_value : g_.steering_value) = o;
    }
    if (steering) g_.heads.steering_index = steering->index;
    if (collision) {
      g_.heads.collision_index = collision->index;
      g_.heads.collision_sigmoid = true;
    } else if (steering) {
      fail(ErrorCode::invalid_model, "{}: no Sigmoid collision head beside the steering output",
           m_.path().string());
    }
    if (steering.has_value() != collision.has_value()) {
      fail(ErrorCode::invalid_model,
           "{}: expected a steering Gather and a collision Gather -> Sigmoid as outputs",
           m_.path().string());
    }
  }

  struct Head {
    int index = 0;
    bool sigmoid = false;
  };

  const OnnxModel& m_;
  FloatReadOptions options_;
  FloatGraph g_;
  std::map<std::string, int> act_;
  std::map<std::string, int> flattened_;
  std::map<std::string, Head> heads_;
  std::string linear_value_;
};

}  // namespace

FloatGraph read_float_model(const OnnxModel& model, const FloatReadOptions& options) {
  return FloatReader(model, options).run();
}

bool is_float_model(const OnnxModel& m) {
  bool has_float_evidence = false;
  for (int i = 0; i < m.node_count(); ++i) {
    const auto& n = m.node(i);
    const std::string& op = n.op_type();
    if (op == "Cast" || op == "Floor" || op == "Div") return false;
    if (op == "Add" && OnnxModel::attribute(n, "in1_rq") != nullptr) return false;
    if (op == "BatchNormalization") has_float_evidence = true;
    if (op == "Conv" && n.input_size() > 1) {
      if (const ConstTensor* w = m.constant(n.input(1)); w != nullptr && !w->is_integer_type) {
        for (double v : w->floats) {
          if (v != std::floor(v)) {
            has_float_evidence = true;
            break;
          }
        }
      }
    }
  }
  return has_float_evidence;
}

}  // namespace wren::frontend
