// ir::OpType -> its descriptor. Adding an op: its descriptor file and one
// entry here.
#include <array>

#include "op_descriptor.h"
#include "wren/base/error.h"

namespace wren::backend::tiling {

// Each defined in its own file.
std::unique_ptr<OpDescriptor> make_conv2d_descriptor(const OpContext& ctx);  // conv2d.cpp
std::unique_ptr<OpDescriptor> make_pool_descriptor(const OpContext& ctx);    // pool.cpp
std::unique_ptr<OpDescriptor> make_add_descriptor(const OpContext& ctx);     // add.cpp
std::unique_ptr<OpDescriptor> make_linear_descriptor(const OpContext& ctx);  // linear.cpp
std::unique_ptr<OpDescriptor> make_conv2d_maxpool_descriptor(
    const OpContext& ctx);  // conv2d_maxpool.cpp

namespace {

struct Entry {
  ir::OpType type;
  DescriptorFactory make;
};

constexpr std::array kDescriptors{
    Entry{ir::OpType::conv2d, &make_conv2d_descriptor},
    Entry{ir::OpType::maxpool, &make_pool_descriptor},
    Entry{ir::OpType::avgpool, &make_pool_descriptor},
    Entry{ir::OpType::add, &make_add_descriptor},
    Entry{ir::OpType::linear, &make_linear_descriptor},
    Entry{ir::OpType::conv2d_maxpool, &make_conv2d_maxpool_descriptor},
};

}  // namespace

DescriptorFactory descriptor_factory(ir::OpType type) {
  for (const Entry& e : kDescriptors)
    if (e.type == type) return e.make;
  return nullptr;
}

std::unique_ptr<OpDescriptor> make_op_descriptor(const OpContext& ctx) {
  const DescriptorFactory make = descriptor_factory(ctx.op.type);
  if (make == nullptr) {
    fail(ErrorCode::internal, "layer '{}': no tiling descriptor for op type {}", ctx.op.name,
         static_cast<int>(ctx.op.type));
  }
  return make(ctx);
}

}  // namespace wren::backend::tiling
