#include "wren/backend/l3_bands.h"

#include <algorithm>

#include "wren/base/error.h"
#include "wren/kernels/types.h"

namespace wren::backend {
namespace {

// Rows of the input window: stride, extent of one window, top padding.
struct RowWindow {
  int stride = 1, span = 1, pad_top = 0, in_h = 1;
};

RowWindow row_window(const ir::Graph& graph, const ir::Op& op) {
  switch (op.type) {
    case ir::OpType::conv2d: {
      const kernels::Conv2dParams& p = op.conv();
      return {p.stride_h, p.span_h(), p.pad_top, p.in_h};
    }
    case ir::OpType::maxpool:
    case ir::OpType::avgpool: {
      const kernels::Pool2dParams& p = op.pool();
      return {p.stride_h, p.k_h, p.pad_top, p.in_h};
    }
    case ir::OpType::add: return {1, 1, 0, graph.tensor(op.output).shape.h};
    default: break;
  }
  fail(ErrorCode::internal, "layer '{}': {} cannot run in row bands", op.name,
       ir::op_type_name(op.type));
}

}  // namespace

bool bandable(const ir::Op& op) {
  return op.type == ir::OpType::conv2d || op.type == ir::OpType::maxpool ||
         op.type == ir::OpType::avgpool || op.type == ir::OpType::add;
}

uint64_t tensor_row_bytes(const ir::Tensor& t) {
  return static_cast<uint64_t>(t.shape.w) * t.shape.c * kernels::dtype_bytes(t.dtype);
}

std::vector<BandRows> layer_bands(const ir::Graph& graph, const ir::Op& op, int rows_per_band) {
  WREN_ASSERT(rows_per_band > 0);
  const RowWindow win = row_window(graph, op);
  const int out_h = graph.tensor(op.output).shape.h;
  std::vector<BandRows> bands;
  for (int r = 0; r < out_h; r += rows_per_band) {
    BandRows b;
    b.out_begin = r;
    b.out_rows = std::min(rows_per_band, out_h - r);
    const int first = r * win.stride - win.pad_top;
    const int end = (r + b.out_rows - 1) * win.stride - win.pad_top + win.span;
    b.pad_top = std::max(0, -first);
    b.pad_bottom = std::max(0, end - win.in_h);
    b.in_begin = std::max(0, first);
    b.in_rows = std::min(end, win.in_h) - b.in_begin;
    bands.push_back(b);
  }
  return bands;
}

int max_band_input_rows(const ir::Graph& graph, const ir::Op& op, int rows_per_band) {
  int rows = 0;
  for (const BandRows& b : layer_bands(graph, op, rows_per_band)) rows = std::max(rows, b.in_rows);
  return rows;
}

ir::OpParams band_params(const ir::Graph& graph, const ir::Op& op, const BandRows& band) {
  switch (op.type) {
    case ir::OpType::conv2d: {
      kernels::Conv2dParams p = op.conv();
      p.in_h = band.in_rows, p.out_h = band.out_rows;
      p.pad_top = band.pad_top, p.pad_bottom = band.pad_bottom;
      return p;
    }
    case ir::OpType::maxpool:
    case ir::OpType::avgpool: {
      kernels::Pool2dParams p = op.pool();
      p.in_h = band.in_rows, p.out_h = band.out_rows;
      p.pad_top = band.pad_top, p.pad_bottom = band.pad_bottom;
      return p;
    }
    case ir::OpType::add: {
      kernels::AddParams p = op.add();
      p.pixels = band.out_rows * graph.tensor(op.output).shape.w;
      return p;
    }
    default: break;
  }
  fail(ErrorCode::internal, "layer '{}': {} cannot run in row bands", op.name,
       ir::op_type_name(op.type));
}

}  // namespace wren::backend
