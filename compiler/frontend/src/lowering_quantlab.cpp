// Quantlab's residual add, whose requantization is in its attributes.
#include <algorithm>
#include <cmath>
#include <optional>

#include "lowering.h"
#include "lowering_helpers.h"

namespace wren::frontend {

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

}  // namespace wren::frontend
