#include "wren/runtime/plan_binding.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "wren/base/error.h"
#include "wren/kernels/requant.h"
#include "wren/kernels/select.h"
#include "wren/schema/plan_params.h"

namespace wren::runtime {
namespace {

using kernels::DType;
using kernels::KernelId;
using kernels::OpKind;

// Arena sizes a plan may ask for: generous for any GAP-class target, small
// enough that a corrupt size cannot make the host allocate gigabytes.
constexpr uint64_t kMaxL1Bytes = 16ull << 20;
constexpr uint64_t kMaxL2Bytes = 64ull << 20;
constexpr uint64_t kMaxL3Bytes = 256ull << 20;

// Where a check failed: "plan 'x': node 3 'conv1' tile 7".
struct Where {
  const std::string& model;
  int node = -1;
  const std::string* node_name = nullptr;
  int tile = -1;

  std::string str() const {
    std::string s = fmt::format("plan '{}'", model);
    if (node >= 0) s += fmt::format(": node {} '{}'", node, node_name ? *node_name : "");
    if (tile >= 0) s += fmt::format(" tile {}", tile);
    return s;
  }
};

template <typename... Args>
[[noreturn]] void bad(const Where& w, fmt::format_string<Args...> format, Args&&... args) {
  fail(ErrorCode::invalid_plan, "{}: {}", w.str(),
       fmt::format(format, std::forward<Args>(args)...));
}

bool valid_dtype(fb::DType t) {
  return static_cast<uint8_t>(t) <= static_cast<uint8_t>(fb::DType::i32);
}
bool valid_level(fb::MemLevel l) {
  return static_cast<uint8_t>(l) <= static_cast<uint8_t>(fb::MemLevel::l3);
}

bool inside(uint64_t offset, uint64_t size, uint64_t limit) {
  return offset <= limit && size <= limit - offset;
}

bool overlaps(const BoundBuffer& a, const BoundBuffer& b) {
  return a.present && b.present && a.bytes > 0 && b.bytes > 0 &&
         uint64_t{a.offset} < uint64_t{b.offset} + b.bytes &&
         uint64_t{b.offset} < uint64_t{a.offset} + a.bytes;
}

uint64_t elems_bytes(uint64_t elements, DType t) {
  return elements * static_cast<uint64_t>(kernels::dtype_bytes(t));
}

OpKind op_kind(fb::OpType t, const Where& w) {
  if (static_cast<uint8_t>(t) > static_cast<uint8_t>(fb::OpType::MAX))
    bad(w, "unknown op type {}", static_cast<int>(t));
  return plan_params::to_kernel(t);
}

// The params union as kernel params, checked against the op and validated.
KernelParams read_params(fb::OpParams type, const void* value, OpKind op, const Where& w,
                         const char* what) {
  if (value == nullptr) bad(w, "{} missing", what);
  switch (type) {
    case fb::OpParams::Conv2dParams: {
      if (op != OpKind::conv2d) break;
      const auto* f = static_cast<const fb::Conv2dParams*>(value);
      if (!valid_dtype(f->in_type()) || !valid_dtype(f->out_type()))
        bad(w, "{}: unknown dtype", what);
      kernels::Conv2dParams p = plan_params::to_kernel(*f);
      if (const std::string why = kernels::validate_conv2d(p); !why.empty())
        bad(w, "{}: {}", what, why);
      return p;
    }
    case fb::OpParams::Pool2dParams: {
      if (op != OpKind::maxpool && op != OpKind::avgpool) break;
      const auto* f = static_cast<const fb::Pool2dParams*>(value);
      if (!valid_dtype(f->in_type()) || !valid_dtype(f->out_type()))
        bad(w, "{}: unknown dtype", what);
      kernels::Pool2dParams p = plan_params::to_kernel(*f);
      if (const std::string why = kernels::validate_pool2d(p); !why.empty())
        bad(w, "{}: {}", what, why);
      return p;
    }
    case fb::OpParams::AddParams: {
      if (op != OpKind::add) break;
      const auto* f = static_cast<const fb::AddParams*>(value);
      if (!valid_dtype(f->in1_type()) || !valid_dtype(f->in2_type()) ||
          !valid_dtype(f->out_type())) {
        bad(w, "{}: unknown dtype", what);
      }
      kernels::AddParams p = plan_params::to_kernel(*f);
      if (const std::string why = kernels::validate_add(p); !why.empty())
        bad(w, "{}: {}", what, why);
      return p;
    }
    case fb::OpParams::LinearParams: {
      if (op != OpKind::linear) break;
      const auto* f = static_cast<const fb::LinearParams*>(value);
      if (!valid_dtype(f->in_type()) || !valid_dtype(f->out_type()))
        bad(w, "{}: unknown dtype", what);
      kernels::LinearParams p = plan_params::to_kernel(*f);
      if (const std::string why = kernels::validate_linear(p); !why.empty())
        bad(w, "{}: {}", what, why);
      return p;
    }
    case fb::OpParams::Conv2dMaxpoolParams: {
      if (op != OpKind::conv2d_maxpool) break;
      const auto* f = static_cast<const fb::Conv2dMaxpoolParams*>(value);
      if ((f->conv() != nullptr &&
           (!valid_dtype(f->conv()->in_type()) || !valid_dtype(f->conv()->out_type()))) ||
          (f->pool() != nullptr &&
           (!valid_dtype(f->pool()->in_type()) || !valid_dtype(f->pool()->out_type())))) {
        bad(w, "{}: unknown dtype", what);
      }
      kernels::Conv2dMaxpoolParams p = plan_params::to_kernel(*f);
      if (const std::string why = kernels::validate_conv2d_maxpool(p); !why.empty())
        bad(w, "{}: {}", what, why);
      return p;
    }
    default: bad(w, "{}: unknown params type {}", what, static_cast<int>(type));
  }
  bad(w, "{}: params type {} does not match the node's op", what, static_cast<int>(type));
}

// Bytes [begin, end) a transfer touches at `level` (one of its two sides).
std::pair<uint64_t, uint64_t> extent_at(const DmaTransfer& x, MemLevel level) {
  const bool dst = x.dst_level == level;
  const uint64_t base = dst ? x.dst_offset : x.src_offset;
  const uint64_t s1 = dst ? x.dst_stride_1 : x.src_stride_1;
  const uint64_t s2 = dst ? x.dst_stride_2 : x.src_stride_2;
  return {base,
          base + (uint64_t{x.count_2} - 1) * s2 + (uint64_t{x.count_1} - 1) * s1 + x.inner_bytes};
}

// `l2_data`: the L2 bytes the plan may use (the rest is reserved).
DmaTransfer checked_transfer(const fb::DmaTransfer* f, MemLevel src, MemLevel dst,
                             const Memories& mem, uint64_t l2_data, const Where& w,
                             const char* what, std::size_t index) {
  if (f == nullptr) bad(w, "{}[{}] missing", what, index);
  const DmaTransfer t = plan::from_fb(*f);
  if (t.src_level != src || t.dst_level != dst) {
    bad(w, "{}[{}]: {} -> {}, expected {} -> {}", what, index, mem_level_name(t.src_level),
        mem_level_name(t.dst_level), mem_level_name(src), mem_level_name(dst));
  }
  try {
    validate_transfer(mem, t);
  } catch (const Error& e) {
    bad(w, "{}[{}]: {}", what, index, e.what());
  }
  // validate_transfer() proved the extent lies inside L2: no overflow here.
  if (const auto [begin, end] = extent_at(t, MemLevel::l2); end > l2_data) {
    bad(w, "{}[{}]: L2 bytes [{}, {}) outside L2's data area ({} of {} bytes)", what, index, begin,
        end, l2_data, mem.size_bytes(MemLevel::l2));
  }
  return t;
}

// Elements each op reads from input `i` and writes, for tensor and buffer checks.
struct Extents {
  uint64_t in1 = 0, in2 = 0, out = 0;
  DType in1_type = DType::u8, in2_type = DType::u8, out_type = DType::u8;
  uint64_t weights = 0;  // int8 bytes
};

Extents extents(const KernelParams& params) {
  Extents e;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, kernels::Conv2dParams>) {
          e.in1 = uint64_t(p.in_h) * p.in_w * p.in_c, e.in1_type = p.in_type;
          e.out = uint64_t(p.out_h) * p.out_w * p.out_c, e.out_type = p.out_type;
          e.weights = uint64_t(p.out_c) * p.k_h * p.k_w * p.in_c_per_group();
        } else if constexpr (std::is_same_v<P, kernels::Pool2dParams>) {
          e.in1 = uint64_t(p.in_h) * p.in_w * p.c, e.in1_type = p.in_type;
          e.out = uint64_t(p.out_h) * p.out_w * p.c, e.out_type = p.out_type;
        } else if constexpr (std::is_same_v<P, kernels::Conv2dMaxpoolParams>) {
          const kernels::Conv2dParams& c = p.conv;
          e.in1 = uint64_t(c.in_h) * c.in_w * c.in_c, e.in1_type = c.in_type;
          e.out = uint64_t(p.pool.out_h) * p.pool.out_w * p.out_channels(), e.out_type = c.out_type;
          e.weights = uint64_t(c.out_c) * c.k_h * c.k_w * c.in_c;
        } else if constexpr (std::is_same_v<P, kernels::AddParams>) {
          e.in1 = e.in2 = uint64_t(p.pixels) * p.c;
          e.out = uint64_t(p.pixels) * p.out_channels();
          e.in1_type = p.in1_type, e.in2_type = p.in2_type, e.out_type = p.out_type;
        } else {
          e.in1 = uint64_t(p.in_features), e.in1_type = p.in_type;
          e.out = uint64_t(p.out_features), e.out_type = p.out_type;
          e.weights = uint64_t(p.in_features) * p.out_features;
        }
      },
      params);
  return e;
}

int out_channels(const KernelParams& params) {
  return std::visit(
      [](const auto& p) -> int {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, kernels::Conv2dParams>)
          return p.out_c;
        else if constexpr (std::is_same_v<P, kernels::Pool2dParams>)
          return p.c;
        else if constexpr (std::is_same_v<P, kernels::AddParams>)
          return p.out_channels();
        else if constexpr (std::is_same_v<P, kernels::Conv2dMaxpoolParams>)
          return p.out_channels();
        else
          return p.out_features;
      },
      params);
}

// The kernel must exist, run `op`, and for convolutions support `params`.
void check_kernel(KernelId id, OpKind op, const KernelParams& params, const Where& w,
                  const char* what) {
  const kernels::KernelInfo& info = kernels::kernel_info(id);
  if (info.op != op) bad(w, "kernel {} does not run this op", info.name);
  if (op == OpKind::conv2d &&
      !kernels::conv2d_supports(id, std::get<kernels::Conv2dParams>(params))) {
    bad(w, "kernel {} cannot run the {}", info.name, what);
  }
}

template <typename T>
const T& get_params(const KernelParams& p) {
  return std::get<T>(p);
}

void bind_tensor_shapes(const BoundPlan& bp, const BoundNode& node, const Where& w) {
  const Extents e = extents(node.params);
  const auto check = [&](int id, uint64_t elements, DType type, const char* what) {
    const BoundTensor& t = bp.tensors[static_cast<std::size_t>(id)];
    if (t.dtype != type || uint64_t(t.h) * t.w * t.c != elements) {
      bad(w, "{} tensor {} '{}' is {}x{}x{} {}, the params need {} elements of {}", what, id,
          t.name, t.h, t.w, t.c, kernels::dtype_name(t.dtype), elements, kernels::dtype_name(type));
    }
  };
  check(node.inputs[0], e.in1, e.in1_type, "input");
  if (node.op == OpKind::add) check(node.inputs[1], e.in2, e.in2_type, "second input");
  check(node.output, e.out, e.out_type, "output");
  // Copies come from a fused layer or a wide add and survive max pooling only.
  const BoundTensor& out_t = bp.tensors[static_cast<std::size_t>(node.output)];
  const int copies =
      node.op == OpKind::conv2d_maxpool
          ? get_params<kernels::Conv2dMaxpoolParams>(node.params).copies
      : node.op == OpKind::add     ? get_params<kernels::AddParams>(node.params).out_copies
      : node.op == OpKind::maxpool ? bp.tensors[static_cast<std::size_t>(node.inputs[0])].copies
                                   : 1;
  if (out_t.copies != copies)
    bad(w, "output tensor '{}' has {} copies, the op gives {}", out_t.name, out_t.copies, copies);
  // Spatial shapes matter to convolution and pooling (flattening is only legal into linear).
  if (const auto* c = std::get_if<kernels::Conv2dParams>(&node.params)) {
    const BoundTensor& in = bp.tensors[static_cast<std::size_t>(node.inputs[0])];
    const BoundTensor& out = bp.tensors[static_cast<std::size_t>(node.output)];
    if (in.h != c->in_h || in.w != c->in_w || out.h != c->out_h || out.w != c->out_w) {
      bad(w, "tensor shapes do not match the convolution params");
    }
  } else if (const auto* f = std::get_if<kernels::Conv2dMaxpoolParams>(&node.params)) {
    const BoundTensor& in = bp.tensors[static_cast<std::size_t>(node.inputs[0])];
    const BoundTensor& out = bp.tensors[static_cast<std::size_t>(node.output)];
    if (in.h != f->conv.in_h || in.w != f->conv.in_w || out.h != f->pool.out_h ||
        out.w != f->pool.out_w) {
      bad(w, "tensor shapes do not match the conv2d_maxpool params");
    }
  } else if (const auto* p = std::get_if<kernels::Pool2dParams>(&node.params)) {
    const BoundTensor& in = bp.tensors[static_cast<std::size_t>(node.inputs[0])];
    const BoundTensor& out = bp.tensors[static_cast<std::size_t>(node.output)];
    if (in.h != p->in_h || in.w != p->in_w || out.h != p->out_h || out.w != p->out_w) {
      bad(w, "tensor shapes do not match the pooling params");
    }
  }
}

void bind_segment(BoundPlan& bp, BoundNode& node, const fb::Node& f, const Memories& mem,
                  const Where& w) {
  const Extents e = extents(node.params);
  const bool needs_weights =
      node.op == OpKind::conv2d || node.op == OpKind::linear || node.op == OpKind::conv2d_maxpool;
  const bool needs_requant =
      node.op == OpKind::avgpool || (needs_weights && e.out_type != DType::i32);
  // Requant scalars.
  if (const fb::RequantInfo* r = f.requant()) {
    node.requant = {true, r->shift(), r->lo(), r->hi(), r->channels(), r->minus_one()};
    const int oc = out_channels(node.params);
    if (r->channels() != 1 && r->channels() != oc) {
      bad(w, "requant.channels is {}, expected 1 or {}", r->channels(), oc);
    }
  } else if (needs_requant) {
    bad(w, "requant missing");
  }
  const fb::ParamSegment* s = f.segment();
  if (s == nullptr) {
    if (needs_weights || needs_requant) bad(w, "segment missing (the op has constant data)");
    return;
  }
  BoundSegment& g = node.segment;
  g.present = true;
  g.blob_offset = s->blob_offset(), g.bytes = s->bytes();
  g.weights_offset = s->weights_offset(), g.weights_bytes = s->weights_bytes();
  g.mul_offset = s->mul_offset(), g.add_offset = s->add_offset(),
  g.requant_bytes = s->requant_bytes();
  g.bias_offset = s->bias_offset(), g.bias_bytes = s->bias_bytes();
  if (!valid_level(s->level()) || s->level() == fb::MemLevel::l1) {
    bad(w, "segment.level must be L2 or L3");
  }
  g.level = static_cast<MemLevel>(s->level());
  g.level_offset = s->level_offset(), g.exec_l2_offset = s->exec_l2_offset();
  if (!inside(g.blob_offset, g.bytes, bp.weights.size())) {
    bad(w, "segment.blob_offset {} + bytes {} outside the {}-byte weights blob", g.blob_offset,
        g.bytes, bp.weights.size());
  }
  if (g.blob_offset % 8 != 0) bad(w, "segment.blob_offset {} is not 8-byte aligned", g.blob_offset);
  const auto part = [&](uint32_t offset, uint64_t bytes, uint32_t align, const char* what) {
    if (!inside(offset, bytes, g.bytes)) {
      bad(w, "segment.{} {} + {} bytes outside the {}-byte segment", what, offset, bytes, g.bytes);
    }
    if (offset % align != 0) bad(w, "segment.{} {} is not {}-byte aligned", what, offset, align);
  };
  if (needs_weights) {
    if (g.weights_bytes != e.weights) {
      bad(w, "segment.weights_bytes is {}, the params need {}", g.weights_bytes, e.weights);
    }
    part(g.weights_offset, g.weights_bytes, 1, "weights_offset");
  }
  if (node.requant.present) {
    if (g.requant_bytes != uint64_t(node.requant.channels) * 8) {
      bad(w, "segment.requant_bytes is {}, expected {} for {} channels", g.requant_bytes,
          uint64_t(node.requant.channels) * 8, node.requant.channels);
    }
    part(g.mul_offset, g.requant_bytes, 8, "mul_offset");
    part(g.add_offset, g.requant_bytes, 8, "add_offset");
    kernels::Requant rq;
    rq.mul.resize(static_cast<std::size_t>(node.requant.channels));
    rq.add.resize(static_cast<std::size_t>(node.requant.channels));
    std::memcpy(rq.mul.data(), bp.weights.data() + g.blob_offset + g.mul_offset, g.requant_bytes);
    std::memcpy(rq.add.data(), bp.weights.data() + g.blob_offset + g.add_offset, g.requant_bytes);
    rq.shift = node.requant.shift, rq.lo = node.requant.lo, rq.hi = node.requant.hi;
    rq.minus_one = node.requant.minus_one;
    if (const std::string why = kernels::validate_requant(rq, node.requant.channels);
        !why.empty()) {
      bad(w, "requant: {}", why);
    }
  }
  if (g.bias_bytes != 0) {
    if (node.op != OpKind::linear || g.bias_bytes != e.out * 4) {
      bad(w, "segment.bias_bytes is {}, expected 0 or {} (linear only)", g.bias_bytes, e.out * 4);
    }
    part(g.bias_offset, g.bias_bytes, 4, "bias_offset");
  }
  if (!inside(g.level_offset, g.bytes, mem.size_bytes(g.level))) {
    bad(w, "segment.level_offset {} + {} bytes outside {} ({} bytes)", g.level_offset, g.bytes,
        mem_level_name(g.level), mem.size_bytes(g.level));
  }
  if (g.level == MemLevel::l2 && !inside(g.level_offset, g.bytes, bp.l2_data_bytes)) {
    bad(w, "segment.level_offset {} + {} bytes outside L2's data area ({} of {} bytes)",
        g.level_offset, g.bytes, bp.l2_data_bytes, bp.arenas.l2_bytes);
  }
  if (!inside(g.exec_l2_offset, g.bytes, bp.l2_data_bytes)) {
    bad(w, "segment.exec_l2_offset {} + {} bytes outside L2's data area ({} of {} bytes)",
        g.exec_l2_offset, g.bytes, bp.l2_data_bytes, bp.arenas.l2_bytes);
  }
  if (g.exec_l2_offset % 8 != 0)
    bad(w, "segment.exec_l2_offset {} is not 8-byte aligned", g.exec_l2_offset);
  if (g.level == MemLevel::l2 && g.level_offset != g.exec_l2_offset) {
    bad(w, "segment in L2 at {} but executed from {}", g.level_offset, g.exec_l2_offset);
  }
}

void bind_tile(const BoundPlan& bp, BoundNode& node, const fb::Tile& f, const Memories& mem,
               const Where& w) {
  BoundTile t;
  t.params = read_params(f.params_type(), f.params(), node.op, w, "params");
  t.in_ch_first = f.in_ch_first();
  t.in_ch_last = f.in_ch_last();
  check_kernel(node.kernel, node.op, t.params, w, "tile params");
  const Extents e = extents(t.params);
  const Extents ne = extents(node.params);
  const bool partial = !t.in_ch_first || !t.in_ch_last;
  if (partial && node.op != OpKind::conv2d && node.op != OpKind::linear)
    bad(w, "input-channel tiling is only for convolutions and linear layers");
  if (e.in1_type != ne.in1_type || e.in2_type != ne.in2_type)
    bad(w, "params input dtype differs from the node's");
  if (t.in_ch_last ? e.out_type != ne.out_type : e.out_type != DType::i32) {
    bad(w, "params out_type {} (expected {})", kernels::dtype_name(e.out_type),
        t.in_ch_last ? kernels::dtype_name(ne.out_type) : "i32 for partial sums");
  }
  if (const auto* c = std::get_if<kernels::Conv2dParams>(&t.params)) {
    const auto& nc = get_params<kernels::Conv2dParams>(node.params);
    if (c->k_h != nc.k_h || c->k_w != nc.k_w || c->stride_h != nc.stride_h ||
        c->stride_w != nc.stride_w || c->dilation_h != nc.dilation_h ||
        c->dilation_w != nc.dilation_w) {
      bad(w, "params kernel size, stride or dilation differ from the node's");
    }
  } else if (const auto* l = std::get_if<kernels::LinearParams>(&t.params)) {
    const auto& nl = get_params<kernels::LinearParams>(node.params);
    if (l->in_features > nl.in_features || l->out_features > nl.out_features ||
        (!partial && l->in_features != nl.in_features)) {
      bad(w, "params {} x {} features outside the node's {} x {}", l->in_features, l->out_features,
          nl.in_features, nl.out_features);
    }
  } else if (const auto* f = std::get_if<kernels::Conv2dMaxpoolParams>(&t.params)) {
    const auto& nf = get_params<kernels::Conv2dMaxpoolParams>(node.params);
    if (f->copies != nf.copies || f->conv.k_h != nf.conv.k_h || f->conv.k_w != nf.conv.k_w ||
        f->conv.stride_h != nf.conv.stride_h || f->conv.stride_w != nf.conv.stride_w ||
        f->conv.in_c != nf.conv.in_c || f->pool.k_h != nf.pool.k_h || f->pool.k_w != nf.pool.k_w ||
        f->pool.stride_h != nf.pool.stride_h || f->pool.stride_w != nf.pool.stride_w) {
      bad(w, "params kernel sizes, strides, input channels or copies differ from the node's");
    }
  } else if (const auto* a = std::get_if<kernels::AddParams>(&t.params)) {
    if (a->out_copies != get_params<kernels::AddParams>(node.params).out_copies)
      bad(w, "params out_copies differ from the node's");
  }
  t.macs = static_cast<uint64_t>(kernels::params_macs(t.params));

  if (const auto* bufs = f.buffers()) {
    for (flatbuffers::uoffset_t i = 0; i < bufs->size(); ++i) {
      const fb::L1Buffer* b = bufs->Get(i);
      if (b == nullptr) bad(w, "buffers[{}] missing", i);
      const auto kind = static_cast<uint8_t>(b->kind());
      if (kind >= kNumBufferKinds) bad(w, "buffers[{}]: unknown kind {}", i, kind);
      BoundBuffer& dst = t.buffers[kind];
      if (dst.present)
        bad(w, "buffers[{}]: second {} buffer", i, buffer_kind_name(BufferKind(kind)));
      dst = {true, b->offset(), b->bytes(), b->bytes_per_core()};
      if (!inside(b->offset(), b->bytes(), bp.l1_budget_bytes)) {
        bad(w, "buffers[{}] ({}): offset {} + {} bytes outside L1's tile budget ({} of {} bytes)",
            i, buffer_kind_name(BufferKind(kind)), b->offset(), b->bytes(), bp.l1_budget_bytes,
            bp.arenas.l1_bytes);
      }
    }
  }
  const auto need = [&](BufferKind kind, uint64_t bytes, uint32_t align) -> const BoundBuffer& {
    const BoundBuffer& b = t.buffer(kind);
    if (!b.present) bad(w, "no {} buffer", buffer_kind_name(kind));
    if (b.bytes < bytes) {
      bad(w, "{} buffer has {} bytes, the params need {}", buffer_kind_name(kind), b.bytes, bytes);
    }
    if (b.offset % align != 0)
      bad(w, "{} buffer offset {} is not {}-byte aligned", buffer_kind_name(kind), b.offset, align);
    return b;
  };
  need(BufferKind::input, elems_bytes(e.in1, e.in1_type), 1);
  if (node.op == OpKind::add) need(BufferKind::input2, elems_bytes(e.in2, e.in2_type), 1);
  if (e.weights > 0) need(BufferKind::weights, e.weights, 1);
  if (t.in_ch_last) need(BufferKind::output, elems_bytes(e.out, e.out_type), 4);
  if (partial) need(BufferKind::psum, e.out * 4, 4);
  const bool rq_used = node.op == OpKind::avgpool || node.op == OpKind::conv2d_maxpool ||
                       ((node.op == OpKind::conv2d || node.op == OpKind::linear) && t.in_ch_last &&
                        e.out_type != DType::i32);
  if (rq_used) {
    t.requant_channels = node.requant.channels == 1 ? 1 : out_channels(t.params);
    need(BufferKind::requant, uint64_t(t.requant_channels) * 16, 8);
  }
  if (node.op == OpKind::linear && node.segment.bias_bytes > 0)
    need(BufferKind::bias, e.out * 4, 4);
  if (node.op == OpKind::conv2d || node.op == OpKind::conv2d_maxpool) {
    const std::size_t scratch = node.op == OpKind::conv2d
                                    ? kernels::conv2d_scratch_bytes(
                                          node.kernel, get_params<kernels::Conv2dParams>(t.params))
                                    : kernels::conv2d_maxpool_scratch_bytes(
                                          get_params<kernels::Conv2dMaxpoolParams>(t.params));
    if (scratch > 0) {
      const BoundBuffer& b = need(BufferKind::im2col, 0, 4);
      if (b.bytes_per_core < scratch) {
        bad(w, "im2col buffer gives {} bytes per core, the kernel needs {}", b.bytes_per_core,
            scratch);
      }
      // Sized for the plan's cores: any core count the executor may run fits.
      if (uint64_t(b.bytes_per_core) * bp.target_cores > b.bytes) {
        bad(w, "im2col buffer of {} bytes holds fewer than the target's {} cores x {} bytes",
            b.bytes, bp.target_cores, b.bytes_per_core);
      }
      if (b.bytes_per_core % 4 != 0)
        bad(w, "im2col bytes_per_core {} is not a multiple of 4", b.bytes_per_core);
    }
  }
  for (int a = 0; a < kNumBufferKinds; ++a) {
    for (int b = a + 1; b < kNumBufferKinds; ++b) {
      if (overlaps(t.buffers[a], t.buffers[b])) {
        bad(w, "{} and {} buffers overlap", buffer_kind_name(BufferKind(a)),
            buffer_kind_name(BufferKind(b)));
      }
    }
  }

  // L1 side of every transfer inside one of this tile's buffers, so that no
  // copy can touch bytes the tile does not own (checked mode guards them).
  const auto check_l1_side = [&](const DmaTransfer& x, const char* what, std::size_t i) {
    // validate_transfer() proved the extent lies inside L1: no overflow here.
    const auto [base, end] = extent_at(x, MemLevel::l1);
    for (const BoundBuffer& b : t.buffers) {
      if (b.present && base >= b.offset && end <= uint64_t{b.offset} + b.bytes) return;
    }
    bad(w, "{}[{}]: L1 bytes [{}, {}) are not inside one of the tile's buffers", what, i, base,
        end);
  };
  t.dma_in_begin = static_cast<uint32_t>(node.tile_transfers.size());
  if (const auto* v = f.dma_in()) {
    for (flatbuffers::uoffset_t i = 0; i < v->size(); ++i) {
      node.tile_transfers.push_back(checked_transfer(v->Get(i), MemLevel::l2, MemLevel::l1, mem,
                                                     bp.l2_data_bytes, w, "dma_in", i));
      check_l1_side(node.tile_transfers.back(), "dma_in", i);
    }
  }
  t.dma_in_count = static_cast<uint32_t>(node.tile_transfers.size()) - t.dma_in_begin;
  t.dma_out_begin = static_cast<uint32_t>(node.tile_transfers.size());
  if (const auto* v = f.dma_out()) {
    for (flatbuffers::uoffset_t i = 0; i < v->size(); ++i) {
      node.tile_transfers.push_back(checked_transfer(v->Get(i), MemLevel::l1, MemLevel::l2, mem,
                                                     bp.l2_data_bytes, w, "dma_out", i));
      check_l1_side(node.tile_transfers.back(), "dma_out", i);
    }
  }
  t.dma_out_count = static_cast<uint32_t>(node.tile_transfers.size()) - t.dma_out_begin;
  node.tiles.push_back(t);
}

bool touches(const BoundBuffer& b, std::pair<uint64_t, uint64_t> r) {
  return b.present && b.bytes > 0 && r.first < uint64_t{b.offset} + b.bytes &&
         uint64_t{b.offset} < r.second;
}

void schedule_tiles(BoundNode& node) {
  for (std::size_t i = 1; i < node.tiles.size(); ++i) {
    BoundTile& t = node.tiles[i];
    const BoundTile& prev = node.tiles[i - 1];
    for (uint32_t k = 0; k < t.dma_in_count && t.dma_in_early; ++k) {
      const auto r = extent_at(node.tile_transfers[t.dma_in_begin + k], MemLevel::l1);
      for (const BoundBuffer& b : prev.buffers) t.dma_in_early = t.dma_in_early && !touches(b, r);
    }
    const BoundBuffer& prev_out = prev.buffer(BufferKind::output);
    if (prev.dma_out_count > 0 && prev_out.present) {
      const std::pair<uint64_t, uint64_t> r{prev_out.offset,
                                            uint64_t{prev_out.offset} + prev_out.bytes};
      t.wait_previous_out =
          touches(t.buffer(BufferKind::output), r) || touches(t.buffer(BufferKind::psum), r);
    }
  }
}

// The input channels (features) a dense conv or linear layer reads per
// output; 0 for ops without input-channel tiling.
int k_tiled_inputs(const KernelParams& params) {
  if (const auto* c = std::get_if<kernels::Conv2dParams>(&params))
    return c->groups == 1 ? c->in_c : 0;
  if (const auto* l = std::get_if<kernels::LinearParams>(&params)) return l->in_features;
  return 0;
}

// Input-channel tiles: the executors carry the psum buffer from one tile of a
// chain to the next, so a chain is consecutive, keeps one output region and
// covers the node's input channels from 0, in order, flagged first and last.
void check_input_channel_chains(const BoundNode& node,
                                const flatbuffers::Vector<flatbuffers::Offset<fb::Tile>>& tiles,
                                Where& w) {
  const int node_inputs = k_tiled_inputs(node.params);
  const fb::Tile* open = nullptr;
  int next = 0;
  for (flatbuffers::uoffset_t i = 0; i < tiles.size(); ++i) {
    const fb::Tile& t = *tiles.Get(i);
    w.tile = static_cast<int>(i);
    if (t.in_ch_first() && t.in_ch_last()) {
      if (open != nullptr) bad(w, "a whole tile inside an input-channel chain");
      continue;
    }
    if (t.in_ch_first()) {
      if (open != nullptr) bad(w, "starts an input-channel chain before the last one ended");
      open = &t;
      next = 0;
    } else if (open == nullptr) {
      bad(w, "continues an input-channel chain that no tile started");
    } else if (t.out_row_begin() != open->out_row_begin() || t.out_rows() != open->out_rows() ||
               t.out_col_begin() != open->out_col_begin() || t.out_cols() != open->out_cols() ||
               t.out_ch_begin() != open->out_ch_begin() || t.out_chs() != open->out_chs()) {
      bad(w, "output region differs from its input-channel chain's");
    }
    if (t.in_ch_begin() != next || t.in_chs() <= 0 ||
        t.in_chs() != k_tiled_inputs(node.tiles[i].params)) {
      bad(w, "input channels {} + {} (params {}), expected to start at {}", t.in_ch_begin(),
          t.in_chs(), k_tiled_inputs(node.tiles[i].params), next);
    }
    next += t.in_chs();
    if (t.in_ch_last()) {
      if (next != node_inputs)
        bad(w, "input-channel chain ends at {} of the node's {}", next, node_inputs);
      open = nullptr;
    }
  }
  if (open != nullptr) bad(w, "input-channel chain not ended by the last tile");
}

// L3 bytes [begin, end) of `t` inside one of `tensors` (ids) living in L3.
bool inside_l3_tensor(const BoundPlan& bp, const std::vector<int>& tensors, const DmaTransfer& t) {
  const auto [begin, end] = extent_at(t, MemLevel::l3);
  for (int id : tensors) {
    const BoundTensor& x = bp.tensors[static_cast<std::size_t>(id)];
    if (x.level == MemLevel::l3 && begin >= x.offset && end <= uint64_t{x.offset} + x.bytes)
      return true;
  }
  return false;
}

bool touches_l3(const BoundPlan& bp, const BoundNode& node) {
  bool any = bp.tensors[static_cast<std::size_t>(node.output)].level == MemLevel::l3;
  for (int id : node.inputs)
    any = any || bp.tensors[static_cast<std::size_t>(id)].level == MemLevel::l3;
  return any;
}

// The node's row bands (plan.fbs L3Band): in tile order, covering every
// tile, their copies between the node's L3 tensors and L2.
void bind_bands(const BoundPlan& bp, BoundNode& node, const fb::Node& f, const Memories& mem,
                const Where& w) {
  const auto* v = f.l3_bands();
  if (v == nullptr || v->size() == 0) {
    if (touches_l3(bp, node)) bad(w, "reads or writes an L3 tensor but has no l3_bands");
    return;
  }
  if (!touches_l3(bp, node)) bad(w, "l3_bands without an L3 input or output");
  uint64_t next_tile = 0;
  for (flatbuffers::uoffset_t bi = 0; bi < v->size(); ++bi) {
    const fb::L3Band* fb_band = v->Get(bi);
    if (fb_band == nullptr) bad(w, "l3_bands[{}] missing", bi);
    if (fb_band->first_tile() < 0 || static_cast<uint64_t>(fb_band->first_tile()) != next_tile ||
        fb_band->tiles() <= 0 ||
        !inside(next_tile, static_cast<uint64_t>(fb_band->tiles()), node.tiles.size())) {
      bad(w, "l3_bands[{}]: tiles [{}, {} + {}) do not continue at tile {} of {}", bi,
          fb_band->first_tile(), fb_band->first_tile(), fb_band->tiles(), next_tile,
          node.tiles.size());
    }
    BoundBand band;
    band.first_tile = static_cast<uint32_t>(fb_band->first_tile());
    band.tiles = static_cast<uint32_t>(fb_band->tiles());
    next_tile += band.tiles;
    const std::string what = fmt::format("l3_bands[{}].load", bi);
    if (const auto* loads = fb_band->load()) {
      for (flatbuffers::uoffset_t i = 0; i < loads->size(); ++i) {
        band.load.push_back(checked_transfer(loads->Get(i), MemLevel::l3, MemLevel::l2, mem,
                                             bp.l2_data_bytes, w, what.c_str(), i));
        if (!inside_l3_tensor(bp, node.inputs, band.load.back()))
          bad(w, "{}[{}]: L3 bytes outside the node's L3 inputs", what, i);
      }
    }
    const std::string what_store = fmt::format("l3_bands[{}].store", bi);
    if (const auto* stores = fb_band->store()) {
      for (flatbuffers::uoffset_t i = 0; i < stores->size(); ++i) {
        band.store.push_back(checked_transfer(stores->Get(i), MemLevel::l2, MemLevel::l3, mem,
                                              bp.l2_data_bytes, w, what_store.c_str(), i));
        if (!inside_l3_tensor(bp, {node.output}, band.store.back()))
          bad(w, "{}[{}]: L3 bytes outside the node's L3 output", what_store, i);
      }
    }
    node.bands.push_back(std::move(band));
  }
  if (next_tile != node.tiles.size())
    bad(w, "l3_bands cover {} of its {} tiles", next_tile, node.tiles.size());
}

// Activations in L3 never share bytes with the weights copied there at bind.
void check_l3_tensors_clear_of_segments(const BoundPlan& bp, const Where& w) {
  for (const BoundTensor& t : bp.tensors) {
    if (t.level != MemLevel::l3) continue;
    for (const BoundNode& n : bp.nodes) {
      const BoundSegment& s = n.segment;
      if (s.present && s.level == MemLevel::l3 &&
          uint64_t{t.offset} < uint64_t{s.level_offset} + s.bytes &&
          uint64_t{s.level_offset} < uint64_t{t.offset} + t.bytes) {
        bad(w, "tensor '{}' overlaps node '{}''s weights in L3", t.name, n.name);
      }
    }
  }
}

}  // namespace

ArenaSizes plan_arena_sizes(const LoadedPlan& plan) {
  const fb::Plan& p = *plan.plan();
  const std::string model = p.model_name() ? p.model_name()->str() : "";
  const fb::Target* t = p.target();
  if (t == nullptr) fail(ErrorCode::invalid_plan, "plan '{}': target missing", model);
  const auto check = [&](uint64_t v, uint64_t max, const char* what) {
    if (v == 0 || v > max) {
      fail(ErrorCode::invalid_plan, "plan '{}': target.{} is {}, expected 1..{}", model, what, v,
           max);
    }
  };
  check(t->l1_bytes(), kMaxL1Bytes, "l1_bytes");
  check(t->l2_bytes(), kMaxL2Bytes, "l2_bytes");
  check(t->l3_bytes(), kMaxL3Bytes, "l3_bytes");
  return ArenaSizes{t->l1_bytes(), t->l2_bytes(), t->l3_bytes()};
}

int plan_target_cores(const LoadedPlan& plan) {
  const fb::Plan& p = *plan.plan();
  const fb::Target* t = p.target();
  const std::string model = p.model_name() ? p.model_name()->str() : "";
  if (t == nullptr) fail(ErrorCode::invalid_plan, "plan '{}': target missing", model);
  if (t->cores() < 1 || t->cores() > kMaxTargetCores) {
    fail(ErrorCode::invalid_plan, "plan '{}': target.cores is {}, expected 1..{}", model,
         t->cores(), kMaxTargetCores);
  }
  return t->cores();
}

BoundPlan bind_plan(const LoadedPlan& plan, const BindOptions& options, const Memories& mem) {
  const fb::Plan& p = *plan.plan();
  BoundPlan bp;
  bp.model_name = p.model_name() ? p.model_name()->str() : "";
  bp.dialect = p.dialect() ? p.dialect()->str() : "";
  const Where top{bp.model_name};
  bp.arenas = plan_arena_sizes(plan);
  if (mem.size_bytes(MemLevel::l1) != bp.arenas.l1_bytes ||
      mem.size_bytes(MemLevel::l2) != bp.arenas.l2_bytes ||
      mem.size_bytes(MemLevel::l3) != bp.arenas.l3_bytes) {
    fail(ErrorCode::internal, "bind: memories are not of the plan's target sizes");
  }
  // The plan's own contract (plan.fbs): tiles in L1's budget, data in L2
  // minus its reserved part, and the cores its im2col scratch is sized for.
  const fb::Target& target = *p.target();
  bp.target_cores = plan_target_cores(plan);
  if (target.l1_budget_bytes() == 0 || target.l1_budget_bytes() > bp.arenas.l1_bytes) {
    bad(top, "target.l1_budget_bytes is {}, expected 1..target.l1_bytes ({})",
        target.l1_budget_bytes(), bp.arenas.l1_bytes);
  }
  bp.l1_budget_bytes = target.l1_budget_bytes();
  if (target.l2_reserved_bytes() >= bp.arenas.l2_bytes) {
    bad(top, "target.l2_reserved_bytes is {}, expected less than target.l2_bytes ({})",
        target.l2_reserved_bytes(), bp.arenas.l2_bytes);
  }
  bp.l2_data_bytes = static_cast<uint32_t>(bp.arenas.l2_bytes - target.l2_reserved_bytes());
  if (options.cores < 1 || options.cores > bp.target_cores) {
    fail(ErrorCode::invalid_config,
         "plan '{}': {} cores requested, the plan was compiled for 1..{}", bp.model_name,
         options.cores, bp.target_cores);
  }
  if (p.weights()) bp.weights.assign(p.weights()->begin(), p.weights()->end());
  if (p.weights_bytes() != bp.weights.size()) {
    bad(top, "weights_bytes is {}, the blob has {}", p.weights_bytes(), bp.weights.size());
  }

  // Tensors.
  if (p.tensors() == nullptr || p.tensors()->size() == 0) bad(top, "no tensors");
  const int n_tensors = static_cast<int>(p.tensors()->size());
  for (int i = 0; i < n_tensors; ++i) {
    const fb::Tensor* f = p.tensors()->Get(static_cast<flatbuffers::uoffset_t>(i));
    if (f == nullptr) bad(top, "tensors[{}] missing", i);
    BoundTensor t;
    t.name = f->name() ? f->name()->str() : "";
    t.h = f->h(), t.w = f->w(), t.c = f->c();
    if (!valid_dtype(f->dtype())) bad(top, "tensor {} '{}': unknown dtype", i, t.name);
    t.dtype = plan_params::to_kernel(f->dtype());
    t.scale = f->scale();
    if (const auto* cs = f->channel_scales()) {
      t.channel_scales.assign(cs->begin(), cs->end());
      if (t.channel_scales.size() != static_cast<std::size_t>(std::max(f->c(), 0)))
        bad(top, "tensor {} '{}': {} channel scales for {} channels", i, t.name,
            t.channel_scales.size(), f->c());
      for (double s : t.channel_scales)
        if (!(std::isfinite(s) && s > 0.0))
          bad(top, "tensor {} '{}': channel scale {} is not a positive number", i, t.name, s);
    }
    t.offset = f->offset(), t.bytes = f->bytes();
    if (t.h <= 0 || t.w <= 0 || t.c <= 0)
      bad(top, "tensor {} '{}': shape {}x{}x{}", i, t.name, t.h, t.w, t.c);
    t.copies = f->copies();
    if (t.copies < 1 || t.c % t.copies != 0)
      bad(top, "tensor {} '{}': {} copies do not divide its {} channels", i, t.name, t.copies, t.c);
    const uint64_t need = elems_bytes(uint64_t(t.h) * t.w * t.c, t.dtype);
    if (need != t.bytes)
      bad(top, "tensor {} '{}': {} bytes, its shape needs {}", i, t.name, t.bytes, need);
    if (f->level() == fb::MemLevel::l3) {
      t.level = MemLevel::l3;
      if (!inside(t.offset, t.bytes, mem.size_bytes(MemLevel::l3))) {
        bad(top, "tensor {} '{}': offset {} + {} bytes outside L3 ({} bytes)", i, t.name, t.offset,
            t.bytes, mem.size_bytes(MemLevel::l3));
      }
    } else if (f->level() != fb::MemLevel::l2) {
      bad(top, "tensor {} '{}': level is neither L2 nor L3", i, t.name);
    } else if (!inside(t.offset, t.bytes, bp.l2_data_bytes)) {
      bad(top, "tensor {} '{}': offset {} + {} bytes outside L2's data area ({} of {} bytes)", i,
          t.name, t.offset, t.bytes, bp.l2_data_bytes, bp.arenas.l2_bytes);
    }
    if (t.offset % 4 != 0)
      bad(top, "tensor {} '{}': offset {} is not 4-byte aligned", i, t.name, t.offset);
    bp.tensors.push_back(std::move(t));
  }
  const auto tensor_id = [&](int id, const Where& w, const char* what) {
    if (id < 0 || id >= n_tensors)
      bad(w, "{} tensor id {} out of range 0..{}", what, id, n_tensors - 1);
    return id;
  };
  bp.input = tensor_id(p.input(), top, "input");
  if (p.outputs() == nullptr || p.outputs()->size() == 0) bad(top, "no outputs");
  for (int id : *p.outputs()) bp.outputs.push_back(tensor_id(id, top, "output"));
  if (const fb::OutputHeads* h = p.heads()) {
    bp.steering_index = h->steering_index();
    bp.collision_index = h->collision_index();
    bp.collision_sigmoid = h->collision_sigmoid();
  }
  // Per-channel output scales are read at the head indices.
  for (int id : bp.outputs) {
    const BoundTensor& t = bp.tensors[static_cast<std::size_t>(id)];
    if (t.channel_scales.empty()) continue;
    for (int index : {bp.steering_index, bp.collision_index})
      if (index < 0 || index >= t.c)
        bad(top, "output '{}': head index {} outside its {} channel scales", t.name, index, t.c);
  }

  // Nodes.
  if (p.nodes() == nullptr || p.nodes()->size() == 0) bad(top, "no nodes");
  std::vector<bool> produced(static_cast<std::size_t>(n_tensors), false);
  produced[static_cast<std::size_t>(bp.input)] = true;
  const int n_nodes = static_cast<int>(p.nodes()->size());
  for (int ni = 0; ni < n_nodes; ++ni) {
    const fb::Node* f = p.nodes()->Get(static_cast<flatbuffers::uoffset_t>(ni));
    if (f == nullptr) bad(top, "nodes[{}] missing", ni);
    BoundNode node;
    node.name = f->name() ? f->name()->str() : "";
    Where w{bp.model_name, ni, &node.name};
    node.op = op_kind(f->op(), w);
    if (!kernels::is_valid_kernel_id(f->kernel())) {
      bad(w, "kernel id {} is not in the kernel table (0..{})", f->kernel(),
          static_cast<int>(kernels::KernelId::count) - 1);
    }
    node.kernel = static_cast<KernelId>(f->kernel());
    node.params = read_params(f->params_type(), f->params(), node.op, w, "node params");
    check_kernel(node.kernel, node.op, node.params, w, "node params");
    const std::size_t arity = node.op == OpKind::add ? 2 : 1;
    if (f->inputs() == nullptr || f->inputs()->size() != arity) {
      bad(w, "{} inputs, expected {}", f->inputs() ? f->inputs()->size() : 0, arity);
    }
    for (int id : *f->inputs()) {
      tensor_id(id, w, "input");
      if (!produced[static_cast<std::size_t>(id)])
        bad(w, "input tensor {} is not produced before it", id);
      node.inputs.push_back(id);
    }
    node.output = tensor_id(f->output(), w, "output");
    if (produced[static_cast<std::size_t>(node.output)])
      bad(w, "output tensor {} produced twice", node.output);
    produced[static_cast<std::size_t>(node.output)] = true;
    for (int id : node.inputs) {
      const BoundTensor& a = bp.tensors[static_cast<std::size_t>(id)];
      const BoundTensor& o = bp.tensors[static_cast<std::size_t>(node.output)];
      if (a.level == o.level && uint64_t{a.offset} < uint64_t{o.offset} + o.bytes &&
          uint64_t{o.offset} < uint64_t{a.offset} + a.bytes) {
        bad(w, "output tensor {} overlaps input tensor {} in {}", node.output, id,
            mem_level_name(a.level));
      }
    }
    bind_tensor_shapes(bp, node, w);
    node.macs = f->macs();
    bind_segment(bp, node, *f, mem, w);
    if (const auto* v = f->l3_prefetch()) {
      for (flatbuffers::uoffset_t i = 0; i < v->size(); ++i) {
        node.l3_prefetch.push_back(checked_transfer(v->Get(i), MemLevel::l3, MemLevel::l2, mem,
                                                    bp.l2_data_bytes, w, "l3_prefetch", i));
      }
    }
    if (!node.l3_prefetch.empty() &&
        (!node.segment.present || node.segment.level != MemLevel::l3)) {
      bad(w, "l3_prefetch without a segment in L3");
    }
    if (f->tiles() == nullptr || f->tiles()->size() == 0) bad(w, "no tiles");
    node.tiles.reserve(f->tiles()->size());
    for (flatbuffers::uoffset_t ti = 0; ti < f->tiles()->size(); ++ti) {
      w.tile = static_cast<int>(ti);
      if (f->tiles()->Get(ti) == nullptr) bad(w, "missing");
      bind_tile(bp, node, *f->tiles()->Get(ti), mem, w);
    }
    check_input_channel_chains(node, *f->tiles(), w);
    w.tile = -1;
    schedule_tiles(node);
    bind_bands(bp, node, *f, mem, w);
    bp.nodes.push_back(std::move(node));
  }
  check_l3_tensors_clear_of_segments(bp, top);
  for (int id : bp.outputs) {
    if (!produced[static_cast<std::size_t>(id)]) bad(top, "output tensor {} is never produced", id);
  }
  return bp;
}

std::optional<OutputQuanta> output_quanta(const BoundPlan& plan) {
  if (plan.outputs.empty()) return std::nullopt;
  const BoundTensor& out = plan.tensors[static_cast<std::size_t>(plan.outputs.front())];
  const double steering = out.scale_of(plan.steering_index);
  const double collision = out.scale_of(plan.collision_index);
  if (!(steering > 0.0 && collision > 0.0)) return std::nullopt;
  return OutputQuanta{static_cast<float>(steering),
                      collision != steering ? static_cast<float>(collision) : 0.0f};
}

}  // namespace wren::runtime
