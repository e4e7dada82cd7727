#include "wren/ir/reference_executor.h"

#include <cstring>

#include "wren/base/error.h"
#include "wren/ir/infer_shapes.h"
#include "wren/ir/text.h"

namespace wren::ir {

int32_t TensorData::at(std::size_t i) const {
  switch (dtype) {
    case DType::u8: return static_cast<int32_t>(static_cast<uint8_t>(bytes.at(i)));
    case DType::i8: return static_cast<int32_t>(static_cast<int8_t>(bytes.at(i)));
    case DType::i32: {
      int32_t v = 0;
      WREN_ASSERT((i + 1) * 4 <= bytes.size());
      std::memcpy(&v, bytes.data() + i * 4, 4);
      return v;
    }
  }
  return 0;
}

TensorData TensorData::zeros(Shape shape, DType dtype) {
  TensorData t;
  t.shape = shape;
  t.dtype = dtype;
  t.bytes.assign(static_cast<std::size_t>(shape.elements()) * kernels::dtype_bytes(dtype),
                 std::byte{0});
  return t;
}

TensorData TensorData::from_values(Shape shape, DType dtype, const std::vector<int32_t>& values) {
  if (static_cast<long long>(values.size()) != shape.elements()) {
    fail(ErrorCode::invalid_data, "{} values given for a tensor of shape {} ({} elements)",
         values.size(), to_text(shape), shape.elements());
  }
  TensorData t = zeros(shape, dtype);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const int32_t v = values[i];
    if (v < kernels::dtype_min(dtype) || v > kernels::dtype_max(dtype)) {
      fail(ErrorCode::invalid_data, "value {} at element {} does not fit {}", v, i,
           kernels::dtype_name(dtype));
    }
    if (dtype == DType::i32) {
      std::memcpy(t.bytes.data() + i * 4, &v, 4);
    } else {
      t.bytes[i] = static_cast<std::byte>(static_cast<uint8_t>(v & 0xff));
    }
  }
  return t;
}

std::vector<TensorData> run_reference(const Graph& graph, const TensorData& input) {
  {
    // The kernels trust their parameters: validate a copy so that a
    // hand-built or corrupted graph is an error, not an out-of-bounds access.
    Graph checked = graph;
    infer_shapes(checked);
  }
  const Tensor& in_t = graph.tensor(graph.input);
  if (input.shape != in_t.shape || input.dtype != in_t.dtype) {
    fail(ErrorCode::invalid_data, "input is {} {}, the model expects {} {}",
         kernels::dtype_name(input.dtype), to_text(input.shape), kernels::dtype_name(in_t.dtype),
         to_text(in_t.shape));
  }
  WREN_ASSERT(input.bytes.size() ==
              static_cast<std::size_t>(input.elements()) * kernels::dtype_bytes(input.dtype));
  // Values by tensor id; only tensors produced so far are filled.
  std::vector<const TensorData*> value(graph.tensors.size(), nullptr);
  value[static_cast<std::size_t>(graph.input)] = &input;
  std::vector<TensorData> outputs;
  outputs.reserve(graph.ops.size());
  auto operand = [&](const Op& op, std::size_t k) -> const TensorData& {
    WREN_ASSERT(k < op.inputs.size());
    const TensorData* v = value.at(static_cast<std::size_t>(op.inputs[k]));
    if (v == nullptr) {
      fail(ErrorCode::internal, "op '{}': input %{} is used before it is computed", op.name,
           op.inputs[k]);
    }
    return *v;
  };
  for (const Op& op : graph.ops) {
    const Tensor& out_t = graph.tensor(op.output);
    TensorData out = TensorData::zeros(out_t.shape, out_t.dtype);
    switch (op.type) {
      case OpType::conv2d: {
        kernels::Conv2dData d;
        d.in = operand(op, 0).bytes.data();
        d.weights = op.weights.data();
        d.rq = op.rq.view();
        d.out = out.bytes.data();
        kernels::conv2d_ref(op.conv(), d);
        break;
      }
      case OpType::conv2d_maxpool:
        kernels::conv2d_maxpool_ref(op.conv_pool(), {operand(op, 0).bytes.data(), op.weights.data(),
                                                     op.rq.view(), out.bytes.data()});
        break;
      case OpType::maxpool:
        kernels::maxpool_ref(op.pool(), operand(op, 0).bytes.data(), out.bytes.data());
        break;
      case OpType::avgpool:
        kernels::avgpool_ref(op.pool(), op.rq.view(), operand(op, 0).bytes.data(),
                             out.bytes.data());
        break;
      case OpType::add:
        kernels::add_ref(op.add(), operand(op, 0).bytes.data(), operand(op, 1).bytes.data(),
                         out.bytes.data());
        break;
      case OpType::linear: {
        kernels::LinearData d;
        d.in = operand(op, 0).bytes.data();
        d.weights = op.weights.data();
        d.bias = op.bias.empty() ? nullptr : op.bias.data();
        d.rq = op.rq.view();
        d.out = out.bytes.data();
        kernels::linear_ref(op.linear(), d);
        break;
      }
    }
    outputs.push_back(std::move(out));
    value[static_cast<std::size_t>(op.output)] = &outputs.back();
  }
  return outputs;
}

}  // namespace wren::ir
