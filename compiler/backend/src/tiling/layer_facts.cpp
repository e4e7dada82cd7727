#include "layer_facts.h"

#include "wren/kernels/select.h"

namespace wren::backend::tiling {
namespace {

void set_window(LayerFacts& f, int k_h, int k_w, int stride_h, int stride_w, int pad_top,
                int pad_bottom, int pad_left, int pad_right) {
  f.k_h = k_h, f.k_w = k_w, f.stride_h = stride_h, f.stride_w = stride_w;
  f.pad_top = pad_top, f.pad_bottom = pad_bottom, f.pad_left = pad_left, f.pad_right = pad_right;
}

void set_conv(LayerFacts& f, const kernels::Conv2dParams& p) {
  f.in_h = p.in_h, f.in_w = p.in_w, f.in_c = p.in_c;
  f.out_h = p.out_h, f.out_w = p.out_w, f.out_c = p.out_c;
  set_window(f, p.k_h, p.k_w, p.stride_h, p.stride_w, p.pad_top, p.pad_bottom, p.pad_left,
             p.pad_right);
}

void set_pool(LayerFacts& f, const kernels::Pool2dParams& p) {
  f.in_h = p.in_h, f.in_w = p.in_w, f.in_c = p.c;
  f.out_h = p.out_h, f.out_w = p.out_w, f.out_c = p.c;
  set_window(f, p.k_h, p.k_w, p.stride_h, p.stride_w, p.pad_top, p.pad_bottom, p.pad_left,
             p.pad_right);
}

void set_tensors(LayerFacts& f, const ir::Tensor& in, const ir::Tensor& out) {
  f.in_h = in.shape.h, f.in_w = in.shape.w, f.in_c = in.shape.c;
  f.out_h = out.shape.h, f.out_w = out.shape.w, f.out_c = out.shape.c;
}

}  // namespace

LayerFacts layer_facts(const ir::Graph& graph, const ir::Op& op, const Target& target) {
  LayerFacts f;
  f.l1_budget_bytes = target.l1_budget_bytes;
  f.requant = !op.rq.mul.empty();
  f.requant_param_bits = op.requant_param_bits;
  f.first_layer = !graph.ops.empty() && &op == &graph.ops.front();
  switch (op.type) {
    case ir::OpType::conv2d: {
      const kernels::Conv2dParams& p = op.conv();
      set_conv(f, p);
      f.family = p.groups == 1              ? LayerFamily::conv
                 : kernels::is_depthwise(p) ? LayerFamily::depthwise
                                            : LayerFamily::grouped;
      f.conv1d = graph.spatial_rank == 1 && kernels::is_conv1d(p);
      f.dilation_w = p.dilation_w;
      break;
    }
    case ir::OpType::conv2d_maxpool:
      set_conv(f, op.conv_pool().conv);
      f.family = LayerFamily::conv_maxpool;
      break;
    case ir::OpType::maxpool:
    case ir::OpType::avgpool:
      set_pool(f, op.pool());
      f.family = LayerFamily::pool;
      break;
    case ir::OpType::add:
      set_tensors(f, graph.tensor(op.inputs.at(0)), graph.tensor(op.output));
      f.family = LayerFamily::add;
      break;
    case ir::OpType::linear:
      f.in_c = op.linear().in_features, f.out_c = op.linear().out_features;
      f.family = LayerFamily::linear;
      break;
  }
  return f;
}

}  // namespace wren::backend::tiling
