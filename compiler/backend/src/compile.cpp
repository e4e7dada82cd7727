#include "wren/backend/compile.h"

#include <algorithm>
#include <cstring>
#include <numeric>

#include "wren/backend/cycle_model.h"
#include "wren/backend/memory_planner.h"
#include "wren/backend/tiler.h"
#include "wren/base/atomic_file.h"
#include "wren/base/error.h"
#include "wren/kernels/requant.h"
#include "wren/schema/plan_params.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

using plan_params::to_fb;

uint64_t align_up(uint64_t v, uint64_t a) {
  return (v + a - 1) / a * a;
}

uint64_t tensor_bytes(const ir::Tensor& t) {
  return static_cast<uint64_t>(t.shape.elements()) * kernels::dtype_bytes(t.dtype);
}

void expect_shape(const ir::Op& op, const ir::Tensor& t, int h, int w, int c, const char* what) {
  if (t.shape.h != h || t.shape.w != w || t.shape.c != c) {
    fail(ErrorCode::invalid_model,
         "layer '{}': {} tensor '{}' is {}x{}x{}, the {} params say {}x{}x{}", op.name, what,
         t.name, t.shape.h, t.shape.w, t.shape.c, ir::op_type_name(op.type), h, w, c);
  }
}

void expect_dtype(const ir::Op& op, const ir::Tensor& t, kernels::DType d, const char* what) {
  if (t.dtype != d) {
    fail(ErrorCode::invalid_model, "layer '{}': {} tensor '{}' is {}, the params say {}", op.name,
         what, t.name, kernels::dtype_name(t.dtype), kernels::dtype_name(d));
  }
}

void check_requant(const ir::Op& op, int channels, bool required) {
  if (!required && op.rq.mul.empty()) return;
  const std::string why = kernels::validate_requant(op.rq, channels);
  if (!why.empty()) fail(ErrorCode::invalid_model, "layer '{}': {}", op.name, why);
}

// Everything the back end relies on about the graph, with messages naming the layer.
void check_graph(const ir::Graph& g) {
  const int n_tensors = static_cast<int>(g.tensors.size());
  if (g.ops.empty()) fail(ErrorCode::invalid_model, "graph '{}' has no layers", g.name);
  if (g.input < 0 || g.input >= n_tensors) {
    fail(ErrorCode::invalid_model, "graph '{}': input tensor id {} out of range", g.name, g.input);
  }
  std::vector<bool> available(static_cast<std::size_t>(n_tensors), false);
  available[static_cast<std::size_t>(g.input)] = true;
  for (const ir::Op& op : g.ops) {
    const std::size_t arity = op.type == ir::OpType::add ? 2 : 1;
    if (op.inputs.size() != arity) {
      fail(ErrorCode::invalid_model, "layer '{}': {} inputs, {} expects {}", op.name,
           op.inputs.size(), ir::op_type_name(op.type), arity);
    }
    for (int id : op.inputs) {
      if (id < 0 || id >= n_tensors || !available[static_cast<std::size_t>(id)]) {
        fail(ErrorCode::invalid_model, "layer '{}': input tensor {} is not produced before it",
             op.name, id);
      }
    }
    if (op.output < 0 || op.output >= n_tensors || available[static_cast<std::size_t>(op.output)]) {
      fail(ErrorCode::invalid_model, "layer '{}': output tensor {} is invalid or produced twice",
           op.name, op.output);
    }
    available[static_cast<std::size_t>(op.output)] = true;
    const ir::Tensor& in = g.tensor(op.inputs[0]);
    const ir::Tensor& out = g.tensor(op.output);
    std::string why;
    switch (op.type) {
      case ir::OpType::conv2d: {
        const auto& p = op.conv();
        why = kernels::validate_conv2d(p);
        if (!why.empty()) break;
        expect_shape(op, in, p.in_h, p.in_w, p.in_c, "input");
        expect_shape(op, out, p.out_h, p.out_w, p.out_c, "output");
        expect_dtype(op, in, p.in_type, "input");
        expect_dtype(op, out, p.out_type, "output");
        const std::size_t w =
            static_cast<std::size_t>(p.out_c) * p.k_h * p.k_w * p.in_c_per_group();
        if (op.weights.size() != w) {
          fail(ErrorCode::invalid_model, "layer '{}': {} weights, expected {} (OHWI {}x{}x{}x{})",
               op.name, op.weights.size(), w, p.out_c, p.k_h, p.k_w, p.in_c_per_group());
        }
        check_requant(op, p.out_c, p.out_type != kernels::DType::i32);
        break;
      }
      case ir::OpType::conv2d_maxpool: {
        const auto& p = op.conv_pool();
        why = kernels::validate_conv2d_maxpool(p);
        if (!why.empty()) break;
        const auto& c = p.conv;
        expect_shape(op, in, c.in_h, c.in_w, c.in_c, "input");
        expect_shape(op, out, p.pool.out_h, p.pool.out_w, p.out_channels(), "output");
        expect_dtype(op, in, c.in_type, "input");
        expect_dtype(op, out, c.out_type, "output");
        const std::size_t w = static_cast<std::size_t>(c.out_c) * c.k_h * c.k_w * c.in_c;
        if (op.weights.size() != w) {
          fail(ErrorCode::invalid_model, "layer '{}': {} weights, expected {} (OHWI {}x{}x{}x{})",
               op.name, op.weights.size(), w, c.out_c, c.k_h, c.k_w, c.in_c);
        }
        check_requant(op, p.out_channels(), true);
        break;
      }
      case ir::OpType::maxpool:
      case ir::OpType::avgpool: {
        const auto& p = op.pool();
        why = kernels::validate_pool2d(p);
        if (!why.empty()) break;
        expect_shape(op, in, p.in_h, p.in_w, p.c, "input");
        expect_shape(op, out, p.out_h, p.out_w, p.c, "output");
        if (op.type == ir::OpType::avgpool) check_requant(op, 1, true);
        break;
      }
      case ir::OpType::add: {
        const auto& p = op.add();
        why = kernels::validate_add(p);
        if (!why.empty()) break;
        const ir::Tensor& in2 = g.tensor(op.inputs[1]);
        for (const ir::Tensor* t : {&in, &in2, &out}) {
          if (t->shape.h * t->shape.w != p.pixels || t->shape.c != p.c) {
            fail(ErrorCode::invalid_model,
                 "layer '{}': tensor '{}' is {}x{}x{}, add expects {} pixels x {}", op.name,
                 t->name, t->shape.h, t->shape.w, t->shape.c, p.pixels, p.c);
          }
        }
        if (!(in.shape == in2.shape) || !(in.shape == out.shape)) {
          fail(ErrorCode::invalid_model,
               "layer '{}': add inputs and output must have the same shape", op.name);
        }
        break;
      }
      case ir::OpType::linear: {
        const auto& p = op.linear();
        why = kernels::validate_linear(p);
        if (!why.empty()) break;
        if (in.shape.elements() != p.in_features || out.shape.elements() != p.out_features) {
          fail(ErrorCode::invalid_model,
               "layer '{}': linear {}->{} on tensors of {} and {} elements", op.name, p.in_features,
               p.out_features, in.shape.elements(), out.shape.elements());
        }
        if (op.weights.size() != static_cast<std::size_t>(p.in_features) * p.out_features) {
          fail(ErrorCode::invalid_model, "layer '{}': {} weights, expected {}", op.name,
               op.weights.size(), static_cast<std::size_t>(p.in_features) * p.out_features);
        }
        if (!op.bias.empty() && op.bias.size() != static_cast<std::size_t>(p.out_features)) {
          fail(ErrorCode::invalid_model, "layer '{}': {} biases, expected {}", op.name,
               op.bias.size(), p.out_features);
        }
        check_requant(op, p.out_features, p.out_type != kernels::DType::i32);
        break;
      }
    }
    if (!why.empty()) fail(ErrorCode::invalid_model, "layer '{}': {}", op.name, why);
    // Copies come from a fused layer and survive max pooling only.
    const int copies = op.type == ir::OpType::conv2d_maxpool ? op.conv_pool().copies
                       : op.type == ir::OpType::maxpool      ? in.copies
                                                             : 1;
    if (out.copies != copies) {
      fail(ErrorCode::invalid_model, "layer '{}': output tensor '{}' has {} copies, expected {}",
           op.name, out.name, out.copies, copies);
    }
  }
  if (g.outputs.empty()) fail(ErrorCode::invalid_model, "graph '{}' has no outputs", g.name);
  for (int id : g.outputs) {
    if (id < 0 || id >= n_tensors || !available[static_cast<std::size_t>(id)]) {
      fail(ErrorCode::invalid_model, "graph '{}': output tensor {} is never produced", g.name, id);
    }
  }
}

struct Lifetime {
  int first = 0, last = -1;  // nodes; last < first: unused
};

std::vector<Lifetime> tensor_lifetimes(const ir::Graph& g) {
  const int n = static_cast<int>(g.ops.size());
  std::vector<Lifetime> life(g.tensors.size());
  life[static_cast<std::size_t>(g.input)] = {0, 0};
  for (int i = 0; i < n; ++i) {
    const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
    life[static_cast<std::size_t>(op.output)] = {i, i};
    for (int id : op.inputs) {
      Lifetime& l = life[static_cast<std::size_t>(id)];
      l.last = std::max(l.last, i);
    }
  }
  for (int id : g.outputs) life[static_cast<std::size_t>(id)].last = n - 1;
  return life;
}

struct MemoryLayout {
  std::vector<PlannedBuffer> l2;    // activations, resident weights, staging
  std::vector<int> tensor_buffer;   // tensor id -> index in l2 (-1: unused)
  std::vector<int> segment_buffer;  // op -> index in l2 (resident or staging), -1: none
  std::vector<bool> in_l3;          // op -> segment streamed from L3
  std::vector<uint64_t> l3_offset;  // op -> offset in L3
  uint64_t l2_peak = 0, l3_bytes = 0;
};

MemoryLayout plan_memory(const ir::Graph& g, const Target& target,
                         const std::vector<ParamLayout>& layouts) {
  const int n = static_cast<int>(g.ops.size());
  const std::vector<Lifetime> life = tensor_lifetimes(g);
  const uint64_t budget = target.l2_usable_bytes();
  std::vector<bool> in_l3(static_cast<std::size_t>(n), false);
  for (;;) {
    MemoryPlanner planner(target.l2_alignment_bytes);
    MemoryLayout m;
    m.tensor_buffer.assign(g.tensors.size(), -1);
    m.segment_buffer.assign(static_cast<std::size_t>(n), -1);
    uint64_t activations = 0;
    for (std::size_t t = 0; t < g.tensors.size(); ++t) {
      if (life[t].last < life[t].first) continue;
      m.tensor_buffer[t] = planner.add_buffer(g.tensors[t].name, tensor_bytes(g.tensors[t]),
                                              life[t].first, life[t].last);
      activations += tensor_bytes(g.tensors[t]);
    }
    for (int i = 0; i < n; ++i) {
      const ParamLayout& l = layouts[static_cast<std::size_t>(i)];
      if (l.bytes == 0) continue;
      const std::string& name = g.ops[static_cast<std::size_t>(i)].name;
      m.segment_buffer[static_cast<std::size_t>(i)] =
          in_l3[static_cast<std::size_t>(i)]
              ? planner.add_buffer(name + ".staging", l.bytes, std::max(0, i - 1), i)
              : planner.add_buffer(name + ".params", l.bytes, 0, n - 1);
    }
    m.l2 = planner.plan();
    m.l2_peak = peak_bytes(m.l2);
    if (m.l2_peak <= budget) {
      m.in_l3 = in_l3;
      m.l3_offset.assign(static_cast<std::size_t>(n), 0);
      for (int i = 0; i < n; ++i) {
        if (!in_l3[static_cast<std::size_t>(i)]) continue;
        m.l3_offset[static_cast<std::size_t>(i)] = m.l3_bytes;
        m.l3_bytes = align_up(m.l3_bytes + layouts[static_cast<std::size_t>(i)].bytes,
                              target.l2_alignment_bytes);
      }
      if (m.l3_bytes > target.l3_bytes) {
        fail(ErrorCode::does_not_fit,
             "network '{}' does not fit: {} bytes of weights in L3 exceed its {} bytes by {}",
             g.name, m.l3_bytes, target.l3_bytes, m.l3_bytes - target.l3_bytes);
      }
      return m;
    }
    // Move the largest resident segment to L3 and try again.
    int largest = -1;
    for (int i = 0; i < n; ++i) {
      const uint32_t bytes = layouts[static_cast<std::size_t>(i)].bytes;
      if (bytes == 0 || in_l3[static_cast<std::size_t>(i)]) continue;
      if (largest < 0 || bytes > layouts[static_cast<std::size_t>(largest)].bytes) largest = i;
    }
    if (largest < 0) {
      fail(
          ErrorCode::does_not_fit,
          "network '{}' fits neither L2 nor L2+L3: with every weight in L3 it needs {} bytes of L2 "
          "({} of activations), {} usable ({} minus {} reserved): {} bytes too many",
          g.name, m.l2_peak, activations, budget, target.l2_bytes, target.l2_reserved_bytes,
          m.l2_peak - budget);
    }
    in_l3[static_cast<std::size_t>(largest)] = true;
  }
}

template <class T>
void append_bytes(std::vector<uint8_t>& blob, std::size_t at, const std::vector<T>& values) {
  if (values.empty()) return;
  std::memcpy(blob.data() + at, values.data(), values.size() * sizeof(T));
}

fb::OpParamsUnion to_union(const ir::OpParams& p) {
  fb::OpParamsUnion u;
  std::visit([&](const auto& v) { u.Set(to_fb(v)); }, p);
  return u;
}

// Cycle estimates are computed in double from the target's costs; a target
// with absurd costs must fail here rather than overflow the conversion (UB).
uint64_t rounded(double cycles) {
  if (!(cycles >= 0.0 && cycles < 0x1p62)) {
    fail(ErrorCode::invalid_config,
         "cycle estimate {} out of range: check the target's cost and DMA numbers", cycles);
  }
  return static_cast<uint64_t>(cycles + 0.5);
}

}  // namespace

CompileResult compile_graph(const ir::Graph& g, const Target& target) {
  check_graph(g);
  const int n = static_cast<int>(g.ops.size());
  std::vector<ParamLayout> layouts;
  for (const ir::Op& op : g.ops) layouts.push_back(param_layout(op));
  const MemoryLayout mem = plan_memory(g, target, layouts);
  const std::vector<Lifetime> life = tensor_lifetimes(g);

  auto plan = std::make_unique<fb::PlanT>();
  plan->schema_version = kPlanSchemaVersion;
  plan->producer = "wren 0.1.0";
  plan->model_name = g.name;
  plan->dialect = ir::dialect_name(g.dialect);
  plan->target = std::make_unique<fb::TargetT>();
  plan->target->name = target.name;
  plan->target->cores = target.cores;
  plan->target->cluster_hz = target.cluster_hz;
  plan->target->fc_hz = target.fc_hz;
  plan->target->l1_bytes = target.l1_bytes;
  plan->target->l1_budget_bytes = target.l1_budget_bytes;
  plan->target->l2_bytes = target.l2_bytes;
  plan->target->l2_reserved_bytes = target.l2_reserved_bytes;
  plan->target->l3_bytes = target.l3_bytes;
  plan->target->description_toml = target.toml_text;
  plan->input = g.input;
  plan->outputs = g.outputs;
  plan->heads = std::make_unique<fb::OutputHeadsT>();
  plan->heads->steering_index = g.heads.steering_index;
  plan->heads->collision_index = g.heads.collision_index;
  plan->heads->collision_sigmoid = g.heads.collision_sigmoid;

  // Tensors.
  for (std::size_t t = 0; t < g.tensors.size(); ++t) {
    const ir::Tensor& src = g.tensors[t];
    auto ft = std::make_unique<fb::TensorT>();
    ft->name = src.name;
    ft->h = src.shape.h, ft->w = src.shape.w, ft->c = src.shape.c;
    ft->dtype = plan_params::to_fb(src.dtype);
    ft->scale = src.scale;
    ft->channel_scales = src.channel_scales;
    ft->copies = src.copies;
    ft->level = fb::MemLevel::l2;
    ft->bytes = static_cast<uint32_t>(tensor_bytes(src));
    const int b = mem.tensor_buffer[t];
    ft->offset = b >= 0 ? static_cast<uint32_t>(mem.l2[static_cast<std::size_t>(b)].offset) : 0;
    ft->first_use = static_cast<int>(t) == g.input ? -1 : life[t].first;
    const bool is_output =
        std::find(g.outputs.begin(), g.outputs.end(), static_cast<int>(t)) != g.outputs.end();
    ft->last_use = is_output ? n : life[t].last;
    plan->tensors.push_back(std::move(ft));
  }

  // Weights blob.
  std::vector<uint64_t> blob_offset(static_cast<std::size_t>(n), 0);
  uint64_t blob_size = 0;
  for (int i = 0; i < n; ++i) {
    blob_offset[static_cast<std::size_t>(i)] = blob_size;
    blob_size = align_up(blob_size + layouts[static_cast<std::size_t>(i)].bytes, 16);
  }
  plan->weights.assign(blob_size, 0);
  for (int i = 0; i < n; ++i) {
    const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
    const ParamLayout& l = layouts[static_cast<std::size_t>(i)];
    if (l.bytes == 0) continue;
    const std::size_t base = blob_offset[static_cast<std::size_t>(i)];
    append_bytes(plan->weights, base + l.weights_offset, op.weights);
    if (l.requant_channels > 0) {
      append_bytes(plan->weights, base + l.mul_offset, op.rq.mul);
      append_bytes(plan->weights, base + l.add_offset, op.rq.add);
    }
    append_bytes(plan->weights, base + l.bias_offset, op.bias);
  }
  plan->weights_bytes = static_cast<uint32_t>(blob_size);

  // Nodes.
  std::vector<double> node_cycles, l3_cycles;
  uint32_t l1_peak = 0;
  for (int i = 0; i < n; ++i) {
    const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
    const ParamLayout& l = layouts[static_cast<std::size_t>(i)];
    LayerPlacement placement;
    for (int id : op.inputs)
      placement.input_l2_offsets.push_back(plan->tensors[static_cast<std::size_t>(id)]->offset);
    placement.output_l2_offset = plan->tensors[static_cast<std::size_t>(op.output)]->offset;
    auto node = std::make_unique<fb::NodeT>();
    double l3 = 0;
    if (l.bytes > 0) {
      const PlannedBuffer& buf =
          mem.l2[static_cast<std::size_t>(mem.segment_buffer[static_cast<std::size_t>(i)])];
      placement.params_l2_offset = static_cast<uint32_t>(buf.offset);
      auto seg = std::make_unique<fb::ParamSegmentT>();
      seg->blob_offset = static_cast<uint32_t>(blob_offset[static_cast<std::size_t>(i)]);
      seg->bytes = l.bytes;
      seg->weights_offset = l.weights_offset, seg->weights_bytes = l.weights_bytes;
      seg->mul_offset = l.mul_offset, seg->add_offset = l.add_offset;
      seg->requant_bytes = l.requant_bytes;
      seg->bias_offset = l.bias_offset, seg->bias_bytes = l.bias_bytes;
      const bool streamed = mem.in_l3[static_cast<std::size_t>(i)];
      seg->level = streamed ? fb::MemLevel::l3 : fb::MemLevel::l2;
      seg->level_offset =
          static_cast<uint32_t>(streamed ? mem.l3_offset[static_cast<std::size_t>(i)] : buf.offset);
      seg->exec_l2_offset = static_cast<uint32_t>(buf.offset);
      if (streamed) {
        const Transfer t{MemLevel::l3,
                         seg->level_offset,
                         MemLevel::l2,
                         seg->exec_l2_offset,
                         l.bytes,
                         1,
                         0,
                         0,
                         1,
                         0,
                         0};
        node->l3_prefetch.push_back(plan::to_fb(t));
        l3 = transfer_cycles(target.l3_l2, t);
      }
      node->segment = std::move(seg);
    }
    if (l.requant_channels > 0) {
      node->requant = std::make_unique<fb::RequantInfoT>();
      node->requant->shift = op.rq.shift;
      node->requant->lo = op.rq.lo;
      node->requant->hi = op.rq.hi;
      node->requant->channels = l.requant_channels;
    }
    const LayerTiling tiling = tile_layer(g, i, target, placement);
    node->name = op.name;
    node->op = static_cast<fb::OpType>(op.type);
    node->kernel = static_cast<uint8_t>(tiling.kernel);
    node->params = to_union(op.params);
    node->inputs = op.inputs;
    node->output = op.output;
    node->tile_out_rows = tiling.shape.out_rows;
    node->tile_out_cols = tiling.shape.out_cols;
    node->tile_out_chs = tiling.shape.out_chs;
    node->tile_in_chs = tiling.shape.in_chs;
    node->l1_bytes = tiling.l1_bytes;
    node->double_buffered = tiling.double_buffered;
    node->macs = static_cast<uint64_t>(op.macs());
    node->source_nodes = op.source_nodes;
    l1_peak = std::max(l1_peak, tiling.l1_bytes);
    for (const Tile& tile : tiling.tiles) {
      auto ft = std::make_unique<fb::TileT>();
      ft->slot = tile.slot;
      ft->out_row_begin = tile.out_row_begin, ft->out_rows = tile.out_rows;
      ft->out_col_begin = tile.out_col_begin, ft->out_cols = tile.out_cols;
      ft->out_ch_begin = tile.out_ch_begin, ft->out_chs = tile.out_chs;
      ft->in_row_begin = tile.in_row_begin, ft->in_rows = tile.in_rows;
      ft->in_col_begin = tile.in_col_begin, ft->in_cols = tile.in_cols;
      ft->in_ch_begin = tile.in_ch_begin, ft->in_chs = tile.in_chs;
      ft->in_ch_first = tile.in_ch_first, ft->in_ch_last = tile.in_ch_last;
      ft->params = to_union(tile.params);
      for (const L1Buffer& b : tile.buffers) {
        auto fbuf = std::make_unique<fb::L1BufferT>();
        fbuf->kind = static_cast<fb::BufferKind>(b.kind);
        fbuf->offset = b.offset, fbuf->bytes = b.bytes, fbuf->slot = b.slot;
        fbuf->bytes_per_core = b.bytes_per_core;
        ft->buffers.push_back(std::move(fbuf));
      }
      for (const Transfer& t : tile.dma_in) ft->dma_in.push_back(plan::to_fb(t));
      for (const Transfer& t : tile.dma_out) ft->dma_out.push_back(plan::to_fb(t));
      ft->cycles = std::make_unique<fb::TileCyclesT>();
      ft->cycles->compute = rounded(tile.time.compute);
      ft->cycles->dma_in = rounded(tile.time.dma_in);
      ft->cycles->dma_out = rounded(tile.time.dma_out);
      node->tiles.push_back(std::move(ft));
    }
    node->cycles = std::make_unique<fb::NodeCyclesT>();
    node->cycles->compute = rounded(tiling.compute_cycles);
    node->cycles->dma_in = rounded(tiling.dma_in_cycles);
    node->cycles->dma_out = rounded(tiling.dma_out_cycles);
    node->cycles->l3 = rounded(l3);
    node_cycles.push_back(static_cast<double>(rounded(tiling.total_cycles)));
    l3_cycles.push_back(static_cast<double>(node->cycles->l3));
    plan->nodes.push_back(std::move(node));
  }
  // Each node's total includes the stall waiting for its own L3 prefetch,
  // which overlaps the previous node: sum of totals == network_cycles().
  uint64_t total = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double previous = i > 0 ? node_cycles[k - 1] : 0;
    const uint64_t stall = rounded(std::max(0.0, l3_cycles[k] - previous));
    fb::NodeCyclesT& c = *plan->nodes[k]->cycles;
    c.total = rounded(node_cycles[k]) + stall;
    c.bound = stall > 0 ? fb::Bound::l3
                        : (c.dma_in + c.dma_out > c.compute ? fb::Bound::dma : fb::Bound::compute);
    total += c.total;
  }
  WREN_ASSERT(total == rounded(network_cycles(node_cycles, l3_cycles)));
  plan->total_cycles = total;
  plan->l1_peak_bytes = l1_peak;
  plan->l2_peak_bytes = static_cast<uint32_t>(mem.l2_peak);
  plan->l3_bytes = static_cast<uint32_t>(mem.l3_bytes);

  // Memory map.
  const auto add_region = [&](const PlannedBuffer& b, fb::RegionKind kind, fb::MemLevel level,
                              uint64_t offset) {
    auto r = std::make_unique<fb::MemoryRegionT>();
    r->name = b.name, r->kind = kind, r->level = level;
    r->offset = static_cast<uint32_t>(offset), r->bytes = static_cast<uint32_t>(b.bytes);
    r->first_use = b.first_use, r->last_use = b.last_use;
    plan->memory_map.push_back(std::move(r));
  };
  for (std::size_t t = 0; t < g.tensors.size(); ++t) {
    if (mem.tensor_buffer[t] >= 0) {
      const PlannedBuffer& b = mem.l2[static_cast<std::size_t>(mem.tensor_buffer[t])];
      add_region(b, fb::RegionKind::activation, fb::MemLevel::l2, b.offset);
    }
  }
  for (int i = 0; i < n; ++i) {
    const int bi = mem.segment_buffer[static_cast<std::size_t>(i)];
    if (bi < 0) continue;
    const PlannedBuffer& b = mem.l2[static_cast<std::size_t>(bi)];
    if (mem.in_l3[static_cast<std::size_t>(i)]) {
      add_region(b, fb::RegionKind::weights_staging, fb::MemLevel::l2, b.offset);
      PlannedBuffer whole = b;
      whole.name = g.ops[static_cast<std::size_t>(i)].name + ".params";
      whole.first_use = 0, whole.last_use = n - 1;
      add_region(whole, fb::RegionKind::weights, fb::MemLevel::l3,
                 mem.l3_offset[static_cast<std::size_t>(i)]);
    } else {
      add_region(b, fb::RegionKind::weights, fb::MemLevel::l2, b.offset);
    }
  }

  CompileResult result;
  result.plan_bytes = pack_plan(*plan);
  result.memory_map_text = format_memory_map(mem.l2, n);
  return result;
}

void write_plan_file(const std::filesystem::path& path, const std::vector<uint8_t>& bytes) {
  write_file_atomic(path, std::span<const std::byte>(
                              reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()));
}

}  // namespace wren::backend
