#include "lowering.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <set>

namespace wren::frontend {

namespace {

constexpr const char* kNemoConv =
    "nemo pattern Conv -> Mul(kappa) -> Add(lambda) -> Cast -> Mul(m) -> Div(2^d) -> Cast.. -> "
    "Clip";
constexpr const char* kQuantlabConv =
    "quantlab pattern Conv -> Mul -> Add -> Div(2^s) -> Floor -> Clip";

bool is_int_type(int64_t onnx_type) {
  return onnx_type == onnx::TensorProto::INT64 || onnx_type == onnx::TensorProto::INT32 ||
         onnx_type == onnx::TensorProto::INT16 || onnx_type == onnx::TensorProto::INT8 ||
         onnx_type == onnx::TensorProto::UINT8;
}

bool checked_mul(int64_t a, int64_t b, int64_t& out) {
  return !__builtin_mul_overflow(a, b, &out);
}
bool checked_add(int64_t a, int64_t b, int64_t& out) {
  return !__builtin_add_overflow(a, b, &out);
}

int log2_exact(int64_t v) {
  return v > 0 && std::has_single_bit(static_cast<uint64_t>(v))
             ? std::countr_zero(static_cast<uint64_t>(v))
             : -1;
}

// Storage type of an activation clamped to [lo, hi]; nullopt when none fits.
std::optional<ir::DType> clamp_dtype(int64_t lo, int64_t hi) {
  if (lo >= 0 && hi <= 255) return ir::DType::u8;
  if (lo >= -128 && hi <= 127) return ir::DType::i8;
  return std::nullopt;
}

}  // namespace

ir::Dialect detect_dialect(const OnnxModel& m) {
  for (int i = 0; i < m.node_count(); ++i) {
    const auto& n = m.node(i);
    if (n.op_type() == "Add" && OnnxModel::attribute(n, "in1_rq") != nullptr) {
      return ir::Dialect::quantlab;
    }
  }
  for (int i = 0; i < m.node_count(); ++i) {
    if (m.node(i).op_type() != "Conv") continue;
    std::string value = m.node(i).output(0);
    std::string seen = "Conv";
    for (int steps = 0; steps < 16; ++steps) {
      const auto& users = m.consumers(value);
      if (users.size() != 1) break;
      const auto& n = m.node(users[0]);
      seen += " -> " + n.op_type();
      if (n.op_type() == "Cast" && is_int_type(OnnxModel::attr_int(n, "to", 0))) {
        return ir::Dialect::nemo;
      }
      if (n.op_type() == "Floor") return ir::Dialect::quantlab;
      if (n.op_type() == "Clip" || n.output_size() != 1) break;
      value = n.output(0);
    }
    fail(ErrorCode::invalid_model,
         "{}: cannot detect the dialect: the chain from node {} is {}, neither a NEMO chain (Mul "
         "-> Add "
         "-> Cast -> Mul -> Div -> Clip) nor a Quantlab one (Mul -> Add -> Div -> Floor -> Clip); "
         "float models need calibration, or force one with --dialect",
         m.path().string(), m.node_label(i), seen);
  }
  fail(ErrorCode::invalid_model, "{}: cannot detect the dialect: the model has no Conv node",
       m.path().string());
}

Lowering::Lowering(const OnnxModel& model, ir::Dialect dialect, std::vector<NodeStatus>& status)
    : model_(model), dialect_(dialect), status_(status) {
  status_.assign(static_cast<std::size_t>(model.node_count()), NodeStatus{});
  for (int i = 0; i < model.node_count(); ++i) {
    status_[i].node = model.node(i).name().empty() ? fmt::format("#{}", i) : model.node(i).name();
    status_[i].op_type = model.node(i).op_type();
  }
  done_.assign(static_cast<std::size_t>(model.node_count()), false);
}

const char* Lowering::conv_pattern() const {
  return dialect_ == ir::Dialect::nemo ? kNemoConv : kQuantlabConv;
}

std::string Lowering::op_name(int node) const {
  const auto& n = model_.node(node);
  return n.name().empty() ? fmt::format("{}_{}", n.op_type(), node) : n.name();
}

void Lowering::mark(int node, NodeStatus::Kind kind, const std::string& wren_op,
                    const std::string& detail) {
  auto& s = status_[static_cast<std::size_t>(node)];
  s.kind = kind;
  s.wren_op = wren_op;
  s.detail = detail;
  done_[static_cast<std::size_t>(node)] = true;
}

int Lowering::sole_consumer(const std::string& value) const {
  const auto& users = model_.consumers(value);
  if (users.size() != 1 || model_.is_graph_output(value)) return -1;
  return users[0];
}

const ConstTensor& Lowering::other_constant(int node, const std::string& value) const {
  const auto& n = model_.node(node);
  if (n.input_size() != 2) {
    const_cast<Lowering*>(this)->fail_at(node, "expected two inputs, found {}", n.input_size());
  }
  const std::string& other = n.input(0) == value ? n.input(1) : n.input(0);
  const ConstTensor* c = model_.constant(other);
  if (c == nullptr) {
    const_cast<Lowering*>(this)->fail_at(
        node, "operand '{}' must be a constant (initializer or Constant node)", other);
  }
  return *c;
}

std::vector<int64_t> Lowering::per_channel(int node, const ConstTensor& c, int channels,
                                           const std::string& what) const {
  const std::string where =
      fmt::format("{}: node {}: {}", model_.path().string(), model_.node_label(node), what);
  std::vector<int64_t> out(static_cast<std::size_t>(channels));
  if (c.size() == 1) {
    std::fill(out.begin(), out.end(), c.integer(0, where));
    return out;
  }
  // Right-aligned NCHW broadcasting: every dim is 1 except the channel axis.
  bool ok = c.dims.size() <= 4 && c.size() == static_cast<std::size_t>(channels);
  for (std::size_t k = 0; ok && k < c.dims.size(); ++k) {
    const std::size_t axis = 4 - c.dims.size() + k;
    ok = axis == 1 ? c.dims[k] == channels : c.dims[k] == 1;
  }
  if (!ok) {
    const_cast<Lowering*>(this)->fail_at(
        node, "{} constant '{}' of shape {} is neither a scalar nor per channel for {} channels",
        what, c.name, dims_text(c.dims), channels);
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = c.integer(i, where);
  return out;
}

int64_t Lowering::scalar(int node, const ConstTensor& c, const std::string& what) const {
  if (c.size() != 1) {
    const_cast<Lowering*>(this)->fail_at(node, "{} constant '{}' of shape {} must be a scalar",
                                         what, c.name, dims_text(c.dims));
  }
  return c.integer(
      0, fmt::format("{}: node {}: {}", model_.path().string(), model_.node_label(node), what));
}

int Lowering::activation(int node, const std::string& value) {
  auto it = act_.find(value);
  if (it == act_.end()) {
    fail_at(node,
            "input '{}' is not the output of a lowered layer (expected the network input or "
            "the end of a conv / pool / add pattern)",
            value);
  }
  return it->second;
}

int Lowering::add_op(ir::Op op, ir::Tensor out, const std::vector<int>& nodes,
                     const std::vector<std::string>& roles) {
  const std::string onnx_value = out.name;
  op.output = graph_.add_tensor(std::move(out));
  const std::string label = fmt::format("{} {}", op.name, ir::op_type_name(op.type));
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    op.source_nodes.push_back(status_[static_cast<std::size_t>(nodes[k])].node);
    mark(nodes[k], NodeStatus::Kind::fused, label, roles[k]);
  }
  act_[onnx_value] = op.output;
  graph_.ops.push_back(std::move(op));
  return graph_.ops.back().output;
}

Lowering::Requant Lowering::parse_requant(int anchor, const std::string& acc_value, int channels,
                                          std::vector<int>& nodes,
                                          std::vector<std::string>& roles) {
  const bool nemo = dialect_ == ir::Dialect::nemo;
  Requant r;
  r.a.assign(static_cast<std::size_t>(channels), 1);
  r.b.assign(static_cast<std::size_t>(channels), 0);
  std::string value = acc_value;
  bool is_int = false;       // ONNX element type of `value` is an integer type
  bool divided = false;      // a Div has been taken
  bool pending_div = false;  // float Div taken, waiting for Floor / Cast(int)
  bool truncating = false;   // the division rounds towards zero (int Div or Cast)
  int last = anchor;
  auto mismatch = [&](int node, const std::string& expected) {
    fail_at(node, "expected {} ({})", expected, conv_pattern());
  };
  for (;;) {
    const int next = sole_consumer(value);
    if (next < 0) {
      fail_at(last,
              "output '{}' must feed exactly one node of the requantization chain, found {} "
              "consumer(s){} ({})",
              value, model_.consumers(value).size(),
              model_.is_graph_output(value) ? " and a graph output" : "", conv_pattern());
    }
    const auto& n = model_.node(next);
    const std::string& op = n.op_type();
    const bool before_div = !divided;
    if (op == "Mul" && before_div) {
      const ConstTensor& c = other_constant(next, value);
      if (c.size() == 1) {
        const int64_t k = scalar(next, c, "multiplier");
        if (!checked_mul(r.m, k, r.m)) fail_at(next, "multiplier overflows int64");
        roles.push_back(fmt::format("requant multiplier {}", k));
      } else {
        const auto k = per_channel(next, c, channels, nemo ? "kappa" : "mul");
        for (std::size_t i = 0; i < k.size(); ++i) {
          int64_t mk = 0;
          if (!checked_mul(k[i], r.m, mk) || !checked_mul(r.a[i], mk, r.a[i]) ||
              !checked_mul(r.b[i], mk, r.b[i])) {
            fail_at(next, "per-channel multiplier overflows int64");
          }
        }
        r.m = 1;
        roles.push_back(nemo ? "kappa (per-channel scale)" : "per-channel mul");
      }
    } else if (op == "Add" && before_div) {
      const auto l =
          per_channel(next, other_constant(next, value), channels, nemo ? "lambda" : "add");
      for (std::size_t i = 0; i < l.size(); ++i) {
        // Fold the pending scalar multiplier first: (x * m) + l.
        if (!checked_mul(r.a[i], r.m, r.a[i]) || !checked_mul(r.b[i], r.m, r.b[i]) ||
            !checked_add(r.b[i], l[i], r.b[i])) {
          fail_at(next, "per-channel offset overflows int64");
        }
      }
      r.m = 1;
      roles.push_back(nemo ? "lambda (per-channel offset)" : "per-channel add");
    } else if (op == "Cast") {
      const bool to_int = is_int_type(OnnxModel::attr_int(n, "to", 0));
      if (pending_div && to_int) {
        pending_div = false;
        truncating = true;
      }
      is_int = to_int;
      roles.push_back(to_int ? "cast to integer" : "cast to float");
    } else if (op == "Div" && before_div) {
      const int64_t divisor = scalar(next, other_constant(next, value), "divisor");
      const int d = log2_exact(divisor);
      if (d < 0) fail_at(next, "divisor {} is not a positive power of two", divisor);
      if (nemo && !is_int) mismatch(next, "Cast to int64 before the requantization Div");
      if (!nemo && is_int) mismatch(next, "a float Div (found an integer one)");
      r.shift = d;
      divided = true;
      pending_div = !is_int;
      truncating = is_int;
      roles.push_back(fmt::format("requant shift 2^{}", d));
    } else if (op == "Floor" && pending_div) {
      pending_div = false;
      roles.push_back("floor of the division");
    } else if (op == "Clip") {
      if (pending_div) {
        mismatch(next, nemo ? "Cast to int64 after the float Div" : "Floor after the Div");
      }
      if (!divided && !nemo) mismatch(next, "Div(2^s) -> Floor before Clip");
      double lo = OnnxModel::attr_float(n, "min", -INFINITY);
      double hi = OnnxModel::attr_float(n, "max", INFINITY);
      if (n.input_size() >= 2 && !n.input(1).empty()) {
        const ConstTensor* c = model_.constant(n.input(1));
        if (c == nullptr) fail_at(next, "clip min must be a constant");
        lo = static_cast<double>(scalar(next, *c, "clip min"));
      }
      if (n.input_size() >= 3 && !n.input(2).empty()) {
        const ConstTensor* c = model_.constant(n.input(2));
        if (c == nullptr) fail_at(next, "clip max must be a constant");
        hi = static_cast<double>(scalar(next, *c, "clip max"));
      }
      // |bound| <= 2^53 also rejects inf and NaN before the casts below (UB for them).
      constexpr double kMaxExactBound = 9007199254740992.0;
      if (!(std::fabs(lo) <= kMaxExactBound) || !(std::fabs(hi) <= kMaxExactBound) ||
          lo != std::floor(lo) || hi != std::floor(hi) || !(lo <= hi)) {
        fail_at(next, "clip bounds [{}, {}] must be finite integers with min <= max", lo, hi);
      }
      const auto type = clamp_dtype(static_cast<int64_t>(lo), static_cast<int64_t>(hi));
      if (!type) fail_at(next, "clip range [{}, {}] fits neither u8 nor i8", lo, hi);
      if (truncating && lo < 0) {
        fail_at(next, "a truncating division followed by a clip below 0 is not a floor shift");
      }
      r.lo = static_cast<int32_t>(lo);
      r.hi = static_cast<int32_t>(hi);
      nodes.push_back(next);
      roles.push_back(fmt::format("clamp [{}, {}]", r.lo, r.hi));
      r.end_value = n.output(0);
      return r;
    } else {
      const char* expected =
          nemo ? (divided ? "Cast or Clip" : "Mul(kappa), Add(lambda), Cast, Mul(m) or Div(2^d)")
               : (divided ? "Floor or Clip" : "Mul, Add or Div(2^s)");
      fail_at(next, "unexpected {} in the requantization chain after {}: expected {} ({})", op,
              model_.node_label(anchor), expected, conv_pattern());
    }
    nodes.push_back(next);
    last = next;
    value = n.output(0);
  }
}

void Lowering::lower_conv(int node) {
  const auto& n = model_.node(node);
  const std::string file = model_.path().string();
  if (n.input_size() < 2) fail_at(node, "Conv needs an input and a weight");
  const int in_id = activation(node, n.input(0));
  const ir::Tensor in = graph_.tensor(in_id);
  const ConstTensor* w = model_.constant(n.input(1));
  if (w == nullptr)
    fail_at(node, "weight '{}' is not an initializer (missing initializer)", n.input(1));
  if (w->dims.size() != 4)
    fail_at(node, "weight '{}' has shape {}, expected OIHW", w->name, dims_text(w->dims));
  const int group = static_cast<int>(OnnxModel::attr_int(n, "group", 1));
  const int out_c = static_cast<int>(w->dims[0]);
  const int in_cg = static_cast<int>(w->dims[1]);
  const int k_h = static_cast<int>(w->dims[2]), k_w = static_cast<int>(w->dims[3]);
  if (group < 1 || in.shape.c % group != 0 || out_c % group != 0 || in_cg * group != in.shape.c) {
    fail_at(node, "weight shape {} with group {} does not fit {} input channels",
            dims_text(w->dims), group, in.shape.c);
  }
  const auto ks = OnnxModel::attr_ints(n, "kernel_shape", {k_h, k_w});
  if (ks != std::vector<int64_t>{k_h, k_w})
    fail_at(node, "kernel_shape differs from the weight's shape");
  for (int64_t d : OnnxModel::attr_ints(n, "dilations", {1, 1})) {
    if (d != 1) fail_at(node, "dilated convolutions are not supported");
  }
  const auto strides = OnnxModel::attr_ints(n, "strides", {1, 1});
  auto pads = OnnxModel::attr_ints(n, "pads", {0, 0, 0, 0});
  if (strides.size() != 2 || pads.size() != 4 || strides[0] < 1 || strides[1] < 1) {
    fail_at(node, "expected 2-D strides and 4 pads");
  }
  const std::string auto_pad = OnnxModel::attr_string(n, "auto_pad", "NOTSET");
  if (auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER") {
    const int64_t in_hw[2] = {in.shape.h, in.shape.w};
    const int64_t k[2] = {k_h, k_w};
    for (int a = 0; a < 2; ++a) {
      const int64_t out = (in_hw[a] + strides[a] - 1) / strides[a];
      const int64_t total = std::max<int64_t>((out - 1) * strides[a] + k[a] - in_hw[a], 0);
      const int64_t small = total / 2, big = total - small;
      pads[a] = auto_pad == "SAME_UPPER" ? small : big;
      pads[a + 2] = auto_pad == "SAME_UPPER" ? big : small;
    }
  } else if (auto_pad == "VALID") {
    pads = {0, 0, 0, 0};
  } else if (auto_pad != "NOTSET") {
    fail_at(node, "auto_pad '{}' is not supported", auto_pad);
  }
  kernels::Conv2dParams p;
  p.in_h = in.shape.h;
  p.in_w = in.shape.w;
  p.in_c = in.shape.c;
  p.out_c = out_c;
  p.k_h = k_h;
  p.k_w = k_w;
  p.stride_h = static_cast<int>(strides[0]);
  p.stride_w = static_cast<int>(strides[1]);
  p.pad_top = static_cast<int>(pads[0]);
  p.pad_left = static_cast<int>(pads[1]);
  p.pad_bottom = static_cast<int>(pads[2]);
  p.pad_right = static_cast<int>(pads[3]);
  p.groups = group;
  p.in_type = in.dtype;
  const int64_t span_h = int64_t{p.in_h} + p.pad_top + p.pad_bottom - k_h;
  const int64_t span_w = int64_t{p.in_w} + p.pad_left + p.pad_right - k_w;
  if (span_h < 0 || span_w < 0 || p.pad_top < 0 || p.pad_left < 0 || p.pad_bottom < 0 ||
      p.pad_right < 0) {
    fail_at(node, "kernel {}x{} does not fit the padded input {}x{}", k_h, k_w, p.in_h, p.in_w);
  }
  p.out_h = static_cast<int>(span_h / p.stride_h + 1);
  p.out_w = static_cast<int>(span_w / p.stride_w + 1);

  ir::Op op;
  op.name = op_name(node);
  op.type = ir::OpType::conv2d;
  op.inputs = {in_id};
  // OIHW -> OHWI, every weight an int8 integer.
  const std::string wwhere = fmt::format("{}: node {}: weight", file, model_.node_label(node));
  op.weights.resize(w->size());
  for (int o = 0; o < out_c; ++o) {
    for (int i = 0; i < in_cg; ++i) {
      for (int y = 0; y < k_h; ++y) {
        for (int x = 0; x < k_w; ++x) {
          const std::size_t src = ((static_cast<std::size_t>(o) * in_cg + i) * k_h + y) * k_w + x;
          const int64_t v = w->integer(src, wwhere);
          if (v < -128 || v > 127)
            fail_at(node, "weight '{}'[{}] = {} is outside int8", w->name, src, v);
          op.weights[((static_cast<std::size_t>(o) * k_h + y) * k_w + x) * in_cg + i] =
              static_cast<int8_t>(v);
        }
      }
    }
  }
  std::vector<int> nodes{node};
  std::vector<std::string> roles{fmt::format("convolution {}x{} stride {}x{} groups {}", k_h, k_w,
                                             p.stride_h, p.stride_w, group)};
  Requant r = parse_requant(node, n.output(0), out_c, nodes, roles);
  if (n.input_size() >= 3 && !n.input(2).empty()) {
    // Bias: acc + bias enters the chain as acc * A + (bias * A + B).
    const ConstTensor* bias = model_.constant(n.input(2));
    if (bias == nullptr) fail_at(node, "bias '{}' is not an initializer", n.input(2));
    if (bias->dims != std::vector<int64_t>{out_c}) {
      fail_at(node, "bias '{}' of shape {} must have shape [{}]", bias->name, dims_text(bias->dims),
              out_c);
    }
    std::vector<int64_t> bv;
    for (int o = 0; o < out_c; ++o) {
      bv.push_back(bias->integer(static_cast<std::size_t>(o),
                                 fmt::format("{}: node {}: bias", file, model_.node_label(node))));
    }
    for (int o = 0; o < out_c; ++o) {
      int64_t t = 0;
      if (!checked_mul(bv[o], r.a[o], t) || !checked_add(r.b[o], t, r.b[o])) {
        fail_at(node, "bias folding overflows int64");
      }
    }
  }
  if (std::abs(r.m) >= (int64_t{1} << 31)) fail_at(node, "requant multiplier {} is too large", r.m);
  for (int o = 0; o < out_c; ++o) {
    if (std::abs(r.a[o]) >= (int64_t{1} << 31) || std::abs(r.b[o]) >= (int64_t{1} << 61)) {
      fail_at(node, "requant parameters of channel {} exceed the int64 contract", o);
    }
  }
  if (dialect_ == ir::Dialect::nemo) {
    op.rq = kernels::Requant::from_nemo(r.a, r.b, r.m, r.shift, r.lo, r.hi);
  } else {
    std::vector<int64_t> mul(r.a), add(r.b);
    for (int o = 0; o < out_c; ++o) {
      mul[o] *= r.m;
      add[o] *= r.m;
    }
    op.rq = kernels::Requant::from_quantlab(std::move(mul), std::move(add), r.shift, r.lo, r.hi);
  }
  const std::string problem = kernels::validate_requant(op.rq, out_c);
  if (!problem.empty()) fail_at(node, "{}", problem);
  p.out_type = *clamp_dtype(r.lo, r.hi);
  op.params = p;
  add_op(std::move(op), ir::Tensor{r.end_value, {p.out_h, p.out_w, p.out_c}, p.out_type, 0.0},
         nodes, roles);
}

void Lowering::lower_maxpool(int node) {
  const auto& n = model_.node(node);
  const int in_id = activation(node, n.input(0));
  const ir::Tensor in = graph_.tensor(in_id);
  const auto ks = OnnxModel::attr_ints(n, "kernel_shape", {});
  const auto strides = OnnxModel::attr_ints(n, "strides", {1, 1});
  auto pads = OnnxModel::attr_ints(n, "pads", {0, 0, 0, 0});
  if (ks.size() != 2 || strides.size() != 2 || pads.size() != 4) {
    fail_at(node, "expected 2-D kernel_shape, strides and 4 pads");
  }
  for (int64_t d : OnnxModel::attr_ints(n, "dilations", {1, 1})) {
    if (d != 1) fail_at(node, "dilated pooling is not supported");
  }
  if (OnnxModel::attr_int(n, "storage_order", 0) != 0) fail_at(node, "storage_order must be 0");
  if (OnnxModel::attr_string(n, "auto_pad", "NOTSET") != "NOTSET") {
    fail_at(node, "auto_pad is not supported for MaxPool");
  }
  if (n.output_size() != 1) fail_at(node, "MaxPool indices output is not supported");
  kernels::Pool2dParams p;
  p.in_h = in.shape.h;
  p.in_w = in.shape.w;
  p.c = in.shape.c;
  p.k_h = static_cast<int>(ks[0]);
  p.k_w = static_cast<int>(ks[1]);
  p.stride_h = static_cast<int>(strides[0]);
  p.stride_w = static_cast<int>(strides[1]);
  p.pad_top = static_cast<int>(pads[0]);
  p.pad_left = static_cast<int>(pads[1]);
  p.pad_bottom = static_cast<int>(pads[2]);
  p.pad_right = static_cast<int>(pads[3]);
  p.in_type = p.out_type = in.dtype;
  const bool ceil_mode = OnnxModel::attr_int(n, "ceil_mode", 0) != 0;
  const int64_t span_h = int64_t{p.in_h} + p.pad_top + p.pad_bottom - p.k_h;
  const int64_t span_w = int64_t{p.in_w} + p.pad_left + p.pad_right - p.k_w;
  if (span_h < 0 || span_w < 0 || p.stride_h < 1 || p.stride_w < 1) {
    fail_at(node, "window {}x{} does not fit the input {}x{}", p.k_h, p.k_w, p.in_h, p.in_w);
  }
  auto out_size = [&](int64_t span, int stride) {
    return static_cast<int>((ceil_mode ? (span + stride - 1) / stride : span / stride) + 1);
  };
  p.out_h = out_size(span_h, p.stride_h);
  p.out_w = out_size(span_w, p.stride_w);
  if (ceil_mode) {
    // The partial last window reads padding, which max pooling ignores.
    p.pad_bottom = std::max(p.pad_bottom, (p.out_h - 1) * p.stride_h + p.k_h - p.in_h - p.pad_top);
    p.pad_right = std::max(p.pad_right, (p.out_w - 1) * p.stride_w + p.k_w - p.in_w - p.pad_left);
  }
  ir::Op op;
  op.name = op_name(node);
  op.type = ir::OpType::maxpool;
  op.inputs = {in_id};
  op.params = p;
  add_op(std::move(op), ir::Tensor{n.output(0), {p.out_h, p.out_w, p.c}, p.out_type, 0.0}, {node},
         {fmt::format("max pooling {}x{} stride {}x{}", p.k_h, p.k_w, p.stride_h, p.stride_w)});
}

void Lowering::lower_nemo_residual(int node) {
  const auto& n = model_.node(node);
  if (n.input_size() != 2) fail_at(node, "expected two inputs");
  std::vector<int> nodes;
  std::vector<std::string> roles;
  int ids[2];
  int64_t factor[2];
  for (int k = 0; k < 2; ++k) {
    const std::string& v = n.input(k);
    const int prod = model_.producer(v);
    if (act_.count(v)) {
      ids[k] = act_.at(v);
      factor[k] = 1;
      continue;
    }
    if (prod < 0 || model_.node(prod).op_type() != "Mul" || sole_consumer(v) != node) {
      fail_at(node,
              "residual operand '{}' must be a lowered activation or Mul(activation, a) "
              "(nemo pattern Mul(a) + Mul(b) -> Add -> Div(c) -> Floor)",
              v);
    }
    const auto& mul = model_.node(prod);
    const bool first_is_act = act_.count(mul.input(0)) > 0;
    const std::string& x = first_is_act ? mul.input(0) : mul.input(1);
    ids[k] = activation(prod, x);
    factor[k] = scalar(prod, other_constant(prod, x), "residual factor");
    nodes.push_back(prod);
    roles.push_back(fmt::format("residual factor {} of input {}", factor[k], k + 1));
  }
  nodes.push_back(node);
  const std::size_t sum_role = roles.size();
  roles.push_back("residual sum");
  const ir::Tensor& t1 = graph_.tensor(ids[0]);
  const ir::Tensor& t2 = graph_.tensor(ids[1]);
  if (!(t1.shape == t2.shape)) {
    fail_at(node, "residual inputs differ in shape: [{}, {}, {}] and [{}, {}, {}] (HWC)",
            t1.shape.h, t1.shape.w, t1.shape.c, t2.shape.h, t2.shape.w, t2.shape.c);
  }
  // Then up to two rescaling stages (x * mul) / div, each ending in a floor
  // (float Div + Floor) or a truncation (integer Div, Cast to int), and a clip.
  struct Stage {
    int64_t mul = 1;
    int64_t div = 1;
    bool truncating = false;
  };
  std::vector<Stage> stages(1);
  std::string value = n.output(0);
  bool is_int = false, pending = false;
  std::optional<std::pair<int64_t, int64_t>> clip;
  int last = node;
  for (;;) {
    const int next = sole_consumer(value);
    if (next < 0) break;  // the sum feeds several layers or is a graph output
    const auto& m = model_.node(next);
    const std::string& op = m.op_type();
    if (op == "Mul" && !pending && model_.constant(m.input(0) == value ? m.input(1) : m.input(0))) {
      if (stages.back().div != 1) stages.emplace_back();
      int64_t k = scalar(next, other_constant(next, value), "rescale multiplier");
      if (!checked_mul(stages.back().mul, k, stages.back().mul)) fail_at(next, "rescale overflows");
      roles.push_back(fmt::format("rescale multiplier {}", k));
    } else if (op == "Div" && !pending) {
      const int64_t d = scalar(next, other_constant(next, value), "residual divisor");
      if (d <= 0) fail_at(next, "divisor {} must be positive", d);
      if (stages.back().div != 1) stages.emplace_back();
      stages.back().div = d;
      stages.back().truncating = is_int;
      pending = !is_int;
      roles.push_back(fmt::format("divide by {}", d));
    } else if (op == "Floor" && pending) {
      pending = false;
      roles.push_back("floor of the division");
    } else if (op == "Cast") {
      const bool to_int = is_int_type(OnnxModel::attr_int(m, "to", 0));
      if (pending && to_int) {
        pending = false;
        stages.back().truncating = true;
      }
      is_int = to_int;
      roles.push_back(to_int ? "cast to integer" : "cast to float");
    } else if (op == "Clip" && !pending) {
      const double lo = OnnxModel::attr_float(m, "min", -INFINITY);
      const double hi = OnnxModel::attr_float(m, "max", INFINITY);
      if (m.input_size() > 1) fail_at(next, "clip bounds as inputs are not supported here");
      if (lo != std::floor(lo) || hi != std::floor(hi) || !(lo <= hi)) {
        fail_at(next, "clip bounds [{}, {}] must be finite integers", lo, hi);
      }
      clip = std::pair{static_cast<int64_t>(lo), static_cast<int64_t>(hi)};
      roles.push_back(fmt::format("clamp [{}, {}]", lo, hi));
      nodes.push_back(next);
      value = m.output(0);
      break;
    } else {
      break;  // the next layer starts here
    }
    nodes.push_back(next);
    last = next;
    value = m.output(0);
  }
  if (pending) fail_at(last, "division result must be floored (expected Floor after the Div)");
  if (stages.size() > 2) fail_at(node, "more than two rescaling stages after the residual Add");

  kernels::AddParams p;
  p.pixels = t1.shape.h * t1.shape.w;
  p.c = t1.shape.c;
  p.in1_type = t1.dtype;
  p.in2_type = t2.dtype;
  const bool signed_in =
      t1.dtype == ir::DType::i8 || t2.dtype == ir::DType::i8 || factor[0] < 0 || factor[1] < 0;
  const auto [lo, hi] = clip.value_or(signed_in ? std::pair<int64_t, int64_t>{-128, 127}
                                                : std::pair<int64_t, int64_t>{0, 255});
  const auto out_type = clamp_dtype(lo, hi);
  if (!out_type) fail_at(node, "residual clamp [{}, {}] fits neither u8 nor i8", lo, hi);
  p.out_type = *out_type;
  p.lo = static_cast<int32_t>(lo);
  p.hi = static_cast<int32_t>(hi);
  if (!clip) {
    // The ONNX keeps the unbounded sum in float; the deployed layer stores 8 bits.
    roles[sum_role] =
        fmt::format("residual sum (no Clip in the ONNX: stored as {}, saturating to [{}, {}])",
                    kernels::dtype_name(p.out_type), p.lo, p.hi);
  }
  for (const Stage& s : stages) {
    if (s.truncating && lo < 0) {
      fail_at(node, "a truncating division followed by a clamp below 0 is not a floor shift");
    }
  }
  auto in_stage = [](int64_t f) { return kernels::AddRequant{f != 1, f, 0, 0}; };
  const Stage first = stages[0];
  const Stage second = stages.size() > 1 ? stages[1] : Stage{};
  if (first.mul != 1) {
    // No division right after the Add: one rescale (S * m) / 2^k of the weighted sum.
    const int s = log2_exact(first.div);
    if (stages.size() != 1 || s < 0) {
      fail_at(node, "residual rescale {}/{} is not a multiplier and a power-of-two shift",
              first.mul, first.div);
    }
    p.in1 = in_stage(factor[0]);
    p.in2 = in_stage(factor[1]);
    p.out = {true, first.mul, 0, s};
  } else if (factor[0] % first.div == 0 && factor[1] % first.div == 0) {
    // floor((x1*a + x2*b) / c) = x1*(a/c) + x2*(b/c) exactly.
    p.in1 = in_stage(factor[0] / first.div);
    p.in2 = in_stage(factor[1] / first.div);
    const int s = log2_exact(second.div);
    if (s < 0) fail_at(node, "rescale divisor {} is not a power of two", second.div);
    if (second.mul != 1 || s != 0) p.out = {true, second.mul, 0, s};
  } else {
    const int s1 = log2_exact(first.div);
    const int s2 = log2_exact(second.div);
    if (s1 < 0 || s2 < 0) {
      fail_at(node, "residual divisor {} neither divides the factors {}, {} nor is a power of two",
              first.div, factor[0], factor[1]);
    }
    if (second.mul != 1 && second.mul != second.div) {
      fail_at(node, "rescale by {}/{} after a non-exact residual division is not representable",
              second.mul, second.div);
    }
    p.in1 = in_stage(factor[0]);
    p.in2 = in_stage(factor[1]);
    // floor(floor(S / 2^s1) / 2^s2) = floor(S / 2^(s1 + s2)); m == div is the identity.
    const int shift = second.mul == second.div ? s1 : s1 + s2;
    p.out = {true, 1, 0, shift};
  }
  ir::Op op;
  op.name = op_name(node);
  op.type = ir::OpType::add;
  op.inputs = {ids[0], ids[1]};
  op.params = p;
  add_op(std::move(op), ir::Tensor{value, t1.shape, p.out_type, 0.0}, nodes, roles);
}

void Lowering::lower_quantlab_residual(int node) {
  const auto& n = model_.node(node);
  if (n.input_size() != 2) fail_at(node, "expected two inputs");
  const int id1 = activation(node, n.input(0));
  const int id2 = activation(node, n.input(1));
  const ir::Tensor& t1 = graph_.tensor(id1);
  const ir::Tensor& t2 = graph_.tensor(id2);
  if (!(t1.shape == t2.shape)) fail_at(node, "residual inputs differ in shape");
  auto stage = [&](const std::string& prefix) {
    kernels::AddRequant r;
    r.enabled = OnnxModel::attr_int(n, prefix + "_rq", 0) != 0;
    r.mul = OnnxModel::attr_int(n, prefix + "_mul", 1);
    r.add = OnnxModel::attr_int(n, prefix + "_add", 0);
    const int64_t shift = OnnxModel::attr_int(n, prefix + "_shift", 0);
    if (shift < 0 || shift > 62)
      fail_at(node, "attribute {}_shift = {} outside [0, 62]", prefix, shift);
    r.shift = static_cast<int>(shift);
    return r;
  };
  kernels::AddParams p;
  p.pixels = t1.shape.h * t1.shape.w;
  p.c = t1.shape.c;
  p.in1_type = t1.dtype;
  p.in2_type = t2.dtype;
  p.in1 = stage("in1");
  p.in2 = stage("in2");
  p.out = stage("out");
  const int64_t levels = OnnxModel::attr_int(n, "out_n_levels", 256);
  if (levels < 2 || levels > 256) fail_at(node, "out_n_levels {} outside [2, 256]", levels);
  p.lo = 0;
  p.hi = static_cast<int32_t>(levels - 1);
  p.out_type = ir::DType::u8;
  std::vector<int> nodes{node};
  std::vector<std::string> roles{
      fmt::format("residual add (in1_rq={} in2_rq={} out_rq={}, clamp [0, {}])",
                  p.in1.enabled ? 1 : 0, p.in2.enabled ? 1 : 0, p.out.enabled ? 1 : 0, p.hi)};
  std::string value = n.output(0);
  const int next = sole_consumer(value);
  if (next >= 0 && model_.node(next).op_type() == "Clip") {
    const auto& c = model_.node(next);
    const double lo = OnnxModel::attr_float(c, "min", 0), hi = OnnxModel::attr_float(c, "max", 255);
    if (lo != std::floor(lo) || hi != std::floor(hi) || lo > hi || lo < 0 || hi > 255) {
      fail_at(next, "clip [{}, {}] after a residual add must be integers within [0, 255]", lo, hi);
    }
    p.lo = std::max<int32_t>(p.lo, static_cast<int32_t>(lo));
    p.hi = std::min<int32_t>(p.hi, static_cast<int32_t>(hi));
    nodes.push_back(next);
    roles.push_back(fmt::format("clamp [{}, {}]", lo, hi));
    value = c.output(0);
  }
  ir::Op op;
  op.name = op_name(node);
  op.type = ir::OpType::add;
  op.inputs = {id1, id2};
  op.params = p;
  add_op(std::move(op), ir::Tensor{value, t1.shape, p.out_type, 0.0}, nodes, roles);
}

void Lowering::lower_linear(int node) {
  std::vector<int> nodes;
  std::vector<std::string> roles;
  int mm = node;
  std::string in_value = model_.node(node).input(0);
  if (model_.node(node).op_type() == "Flatten") {
    const auto& f = model_.node(node);
    if (OnnxModel::attr_int(f, "axis", 1) != 1)
      fail_at(node, "only Flatten with axis 1 is supported");
    nodes.push_back(node);
    roles.push_back("flatten (weights permuted from CHW to HWC order)");
    mm = sole_consumer(f.output(0));
    if (mm < 0 || (model_.node(mm).op_type() != "MatMul" && model_.node(mm).op_type() != "Gemm")) {
      fail_at(node, "Flatten must feed exactly one MatMul or Gemm");
    }
  }
  const auto& n = model_.node(mm);
  const int in_id = activation(node, in_value);
  const ir::Tensor in = graph_.tensor(in_id);
  const int features = static_cast<int>(in.shape.elements());
  const bool gemm = n.op_type() == "Gemm";
  if (n.input_size() < 2) fail_at(mm, "expected a weight input");
  const ConstTensor* w = model_.constant(n.input(1));
  if (w == nullptr)
    fail_at(mm, "weight '{}' is not an initializer (missing initializer)", n.input(1));
  bool trans_b = false;
  if (gemm) {
    if (OnnxModel::attr_int(n, "transA", 0) != 0) fail_at(mm, "transA is not supported");
    if (OnnxModel::attr_float(n, "alpha", 1.0) != 1.0 ||
        OnnxModel::attr_float(n, "beta", 1.0) != 1.0) {
      fail_at(mm, "alpha and beta must be 1");
    }
    trans_b = OnnxModel::attr_int(n, "transB", 0) != 0;
  }
  if (w->dims.size() != 2)
    fail_at(mm, "weight '{}' of shape {} must be 2-D", w->name, dims_text(w->dims));
  const int64_t w_in = trans_b ? w->dims[1] : w->dims[0];
  const int out_f = static_cast<int>(trans_b ? w->dims[0] : w->dims[1]);
  if (w_in != features) {
    fail_at(mm, "weight '{}' of shape {} does not take the {} features of its input", w->name,
            dims_text(w->dims), features);
  }
  ir::Op op;
  op.name = op_name(mm);
  op.type = ir::OpType::linear;
  op.inputs = {in_id};
  op.weights.resize(static_cast<std::size_t>(out_f) * features);
  const std::string where =
      fmt::format("{}: node {}: weight", model_.path().string(), model_.node_label(mm));
  const int hw = in.shape.h * in.shape.w;
  for (int c = 0; c < in.shape.c; ++c) {
    for (int s = 0; s < hw; ++s) {
      const std::size_t chw = static_cast<std::size_t>(c) * hw + s;  // ONNX flatten index
      const std::size_t hwc = static_cast<std::size_t>(s) * in.shape.c + c;
      for (int o = 0; o < out_f; ++o) {
        const std::size_t src =
            trans_b ? static_cast<std::size_t>(o) * features + chw : chw * out_f + o;
        const int64_t v = w->integer(src, where);
        if (v < -128 || v > 127)
          fail_at(mm, "weight '{}'[{}] = {} is outside int8", w->name, src, v);
        op.weights[static_cast<std::size_t>(o) * features + hwc] = static_cast<int8_t>(v);
      }
    }
  }
  if (gemm && n.input_size() >= 3 && !n.input(2).empty()) {
    const ConstTensor* b = model_.constant(n.input(2));
    if (b == nullptr) fail_at(mm, "bias '{}' is not an initializer", n.input(2));
    if (b->size() != 1 && b->size() != static_cast<std::size_t>(out_f)) {
      fail_at(mm, "bias of shape {} does not fit {} outputs", dims_text(b->dims), out_f);
    }
    for (int o = 0; o < out_f; ++o) {
      const int64_t v = b->integer(b->size() == 1 ? 0 : o, where + " bias");
      if (v < INT32_MIN || v > INT32_MAX) fail_at(mm, "bias {} is outside int32", v);
      op.bias.push_back(static_cast<int32_t>(v));
    }
  }
  kernels::LinearParams p;
  p.in_features = features;
  p.out_features = out_f;
  p.in_type = in.dtype;
  p.out_type = ir::DType::i32;
  op.params = p;
  nodes.push_back(mm);
  roles.push_back(fmt::format("fully connected {} -> {}, int32 outputs", features, out_f));
  const std::string out_value = n.output(0);
  add_op(std::move(op), ir::Tensor{out_value, {1, 1, out_f}, ir::DType::i32, 0.0}, nodes, roles);
  linear_value_ = out_value;
  lower_heads(mm, out_value);
}

void Lowering::lower_heads(int linear_node, const std::string& value) {
  const std::string label = fmt::format("{} linear", op_name(linear_node));
  graph_.heads = ir::OutputHeads{0, 1, false};
  std::vector<std::string> frontier{value};
  bool steering_seen = false;
  while (!frontier.empty()) {
    const std::string v = frontier.back();
    frontier.pop_back();
    for (int c : model_.consumers(v)) {
      if (done_[static_cast<std::size_t>(c)]) continue;
      const auto& n = model_.node(c);
      const std::string& op = n.op_type();
      if (op == "Gather" && n.input(0) == value) {
        const ConstTensor* idx = model_.constant(n.input(1));
        const int64_t axis = OnnxModel::attr_int(n, "axis", 0);
        if (idx == nullptr || (axis != 1 && axis != -1)) {
          fail_at(c,
                  "only Gather of a constant index along axis 1 of the linear output is supported");
        }
        const int64_t k = scalar(c, *idx, "gather index");
        const int outs = graph_.ops.back().linear().out_features;
        if (k < 0 || k >= outs) fail_at(c, "gather index {} outside [0, {})", k, outs);
        bool sigmoid = false;
        for (int u : model_.consumers(n.output(0)))
          sigmoid |= model_.node(u).op_type() == "Sigmoid";
        if (sigmoid) {
          graph_.heads.collision_index = static_cast<int>(k);
          graph_.heads.collision_sigmoid = true;
        } else {
          graph_.heads.steering_index = static_cast<int>(k);
          steering_seen = true;
        }
        mark(c, NodeStatus::Kind::head, label,
             fmt::format("output head: element {} ({})", k, sigmoid ? "collision" : "steering"));
      } else if (op == "Sigmoid" || op == "Unsqueeze" || op == "Concat" || op == "Identity") {
        mark(c, NodeStatus::Kind::head, label,
             op == "Sigmoid" ? "collision probability (post-processing)" : "output packaging");
      } else {
        fail_at(c,
                "{} after the final linear layer is not supported (only Gather, Sigmoid, "
                "Unsqueeze, Concat)",
                op);
      }
      for (const auto& o : n.output()) frontier.push_back(o);
    }
  }
  (void)steering_seen;
}

ir::Graph Lowering::run() {
  const std::string file = model_.path().string();
  graph_.name = model_.path().stem().string();
  graph_.dialect = dialect_;
  graph_.heads = ir::OutputHeads{0, 1, false};
  const auto& in = model_.input();
  const auto& dims = in.type().tensor_type().shape().dim();
  std::vector<int64_t> shape;
  for (const auto& d : dims) shape.push_back(d.has_dim_value() ? d.dim_value() : -1);
  if (shape.size() == 4 && shape[0] == -1) shape[0] = 1;  // symbolic batch
  if (shape.size() != 4 || shape[0] != 1 || shape[1] <= 0 || shape[2] <= 0 || shape[3] <= 0) {
    fail(ErrorCode::invalid_model, "{}: input '{}' has shape {}, expected [1, C, H, W]", file,
         in.name(), dims_text(shape));
  }
  // Keeps int dimensions exact and a tiny file from asking for a huge tensor.
  constexpr int64_t kMaxInputElements = int64_t{1} << 26;
  if (shape[1] > kMaxInputElements || shape[2] > kMaxInputElements ||
      shape[3] > kMaxInputElements || shape[1] * shape[2] > kMaxInputElements ||
      shape[1] * shape[2] * shape[3] > kMaxInputElements) {
    fail(ErrorCode::invalid_model,
         "{}: input '{}' has shape {}, more than {} elements (kMaxInputElements)", file, in.name(),
         dims_text(shape), kMaxInputElements);
  }
  graph_.input = graph_.add_tensor(ir::Tensor{
      in.name(),
      {static_cast<int>(shape[2]), static_cast<int>(shape[3]), static_cast<int>(shape[1])},
      ir::DType::u8,
      0.0});
  act_[in.name()] = graph_.input;

  for (int i = 0; i < model_.node_count(); ++i) {
    if (done_[static_cast<std::size_t>(i)]) continue;
    const auto& n = model_.node(i);
    const std::string& op = n.op_type();
    if (op == "Constant") {
      mark(i, NodeStatus::Kind::constant, "", "constant operand");
    } else if (op == "Conv") {
      lower_conv(i);
    } else if (op == "MaxPool") {
      lower_maxpool(i);
    } else if (op == "Mul" && dialect_ == ir::Dialect::nemo) {
      // Mul(activation, a) feeding a residual Add: taken by that Add.
      const int add = sole_consumer(n.output(0));
      const bool feeds_residual = add >= 0 && model_.node(add).op_type() == "Add" &&
                                  !model_.is_constant(model_.node(add).input(0)) &&
                                  !model_.is_constant(model_.node(add).input(1));
      if (!feeds_residual) {
        fail_at(i,
                "Mul outside a requantization chain must be a residual factor feeding an Add "
                "of two activations");
      }
    } else if (op == "Add") {
      if (n.input_size() != 2 || model_.is_constant(n.input(0)) || model_.is_constant(n.input(1))) {
        fail_at(i, "Add with a constant operand outside a requantization chain");
      }
      if (dialect_ == ir::Dialect::nemo) {
        lower_nemo_residual(i);
      } else {
        lower_quantlab_residual(i);
      }
    } else if (op == "Flatten" || op == "MatMul" || op == "Gemm") {
      lower_linear(i);
    } else if (op == "Identity" || op == "Dropout") {
      act_[n.output(0)] = activation(i, n.input(0));
      mark(i, NodeStatus::Kind::fused, "", "identity (no computation)");
    } else if (op == "Gather" || op == "Sigmoid" || op == "Unsqueeze" || op == "Concat") {
      fail_at(i, "{} is only supported as an output head after the final linear layer", op);
    } else {
      fail_at(i,
              "unsupported operator {} in the {} dialect (supported: Conv, MaxPool, Mul, Add, "
              "Div, Floor, Cast, Clip, Flatten, MatMul, Gemm, Gather, Sigmoid, Unsqueeze, "
              "Concat, Constant, Identity)",
              op, ir::dialect_name(dialect_));
    }
  }
  std::set<int> outs;
  for (const auto& name : model_.output_names()) {
    auto it = act_.find(name);
    if (it != act_.end()) {
      if (outs.insert(it->second).second) graph_.outputs.push_back(it->second);
      continue;
    }
    const int p = model_.producer(name);
    if (p >= 0 && status_[static_cast<std::size_t>(p)].kind == NodeStatus::Kind::head) {
      const int id = act_.at(linear_value_);
      if (outs.insert(id).second) graph_.outputs.push_back(id);
      continue;
    }
    fail(ErrorCode::invalid_model, "{}: graph output '{}' is not produced by a lowered layer", file,
         name);
  }
  return std::move(graph_);
}

}  // namespace wren::frontend
