// The fast mode's kernel table: whole layers on their L2 tensors and the
// plan's weights blob, dense undilated convolutions on the host's packed
// SIMD kernel.
#include <algorithm>

#include "wren/runtime/kernel_table.h"

namespace wren::runtime {
namespace {

namespace host = kernels::host;

constexpr std::size_t align64(std::size_t v) {
  return (v + 63) / 64 * 64;
}

// The node's call on the plan's own kernel, every operand in place.
KernelCall layer_call(const BoundPlan& plan, const BoundNode& node) {
  KernelCall call = plan_kernel_call(node.kernel, node.params);
  const auto tensor = [&](int id) {
    const BoundTensor& t = plan.tensors[static_cast<std::size_t>(id)];
    return OperandRef{t.level == MemLevel::l3 ? Space::l3 : Space::l2, t.offset, t.bytes};
  };
  call.operand(Operand::in) = tensor(node.inputs[0]);
  if (node.inputs.size() > 1) call.operand(Operand::in2) = tensor(node.inputs[1]);
  call.operand(Operand::out) = tensor(node.output);
  const BoundSegment& seg = node.segment;
  const auto blob = [&](uint32_t offset, uint32_t bytes) {
    return OperandRef{Space::weights, seg.blob_offset + offset, bytes};
  };
  if (seg.present && seg.weights_bytes > 0)
    call.operand(Operand::weights) = blob(seg.weights_offset, seg.weights_bytes);
  if (seg.present && seg.bias_bytes > 0)
    call.operand(Operand::bias) = blob(seg.bias_offset, seg.bias_bytes);
  if (node.requant.present) {
    call.operand(Operand::rq_mul) = blob(seg.mul_offset, seg.requant_bytes);
    call.operand(Operand::rq_add) = blob(seg.add_offset, seg.requant_bytes);
    call.rq_shift = node.requant.shift, call.rq_lo = node.requant.lo;
    call.rq_hi = node.requant.hi, call.rq_per_channel = node.requant.channels > 1;
    call.rq_minus_one = node.requant.minus_one;
  }
  return call;
}

// The requantization run_kernel_call will pass for `call` (same pointers).
kernels::RequantView requant_view(const BoundPlan& plan, const KernelCall& call) {
  const auto at = [&](Operand o) {
    return reinterpret_cast<const int64_t*>(plan.weights.data() + call.operand(o).offset);
  };
  kernels::RequantView rq;
  rq.mul = at(Operand::rq_mul), rq.add = at(Operand::rq_add);
  rq.shift = call.rq_shift, rq.lo = call.rq_lo, rq.hi = call.rq_hi;
  rq.per_channel = call.rq_per_channel, rq.minus_one = call.rq_minus_one;
  return rq;
}

}  // namespace

LayerKernels layer_kernel_table(const BoundPlan& plan, kernels::Isa isa, int cores) {
  LayerKernels k;
  KernelTable& t = k.table;
  // The entries point at their packed weights: no reallocation.
  k.packed.reserve(plan.nodes.size());
  // Host space: every thread's scratch first, then the int32 conv maps.
  struct Map {
    std::size_t call;
    Operand operand;
  };
  std::vector<Map> maps;
  std::size_t per_thread = 0, maps_bytes = 0;
  for (const BoundNode& node : plan.nodes) {
    t.node_begin.push_back(t.calls.size());
    KernelCall call = layer_call(plan, node);
    const auto weights = [&]() -> const int8_t* {
      return reinterpret_cast<const int8_t*>(plan.weights.data() + node.segment.blob_offset +
                                             node.segment.weights_offset);
    };
    std::size_t scratch = 0;
    if (const auto* p = std::get_if<kernels::Conv2dParams>(&node.params)) {
      // Dilated convs keep the plan's dilation-aware im2col kernel: the host
      // kernel unfolds dense windows only; its SIMD epilogues shift, so a
      // 2^d - 1 divisor keeps the plan's kernel too.
      if (!p->dilated() && !node.requant.minus_one && host::host_conv2d_supports(*p)) {
        k.packed.push_back(host::pack_conv2d(*p, weights(), isa));
        if (p->out_type != kernels::DType::i32 && node.requant.present)
          host::prepare_requant(k.packed.back(), requant_view(plan, call), false);
        call.name = "host_conv2d";
        call.fn = kernels::host_conv2d_call;
        call.prepared = &k.packed.back();
        scratch = host::host_conv2d_scratch_bytes(k.packed.back());
      } else {
        scratch = kernels::conv2d_scratch_bytes(node.kernel, *p);
      }
    } else if (const auto* f = std::get_if<kernels::Conv2dMaxpoolParams>(&node.params)) {
      // The SIMD convolution to int32 over the whole map, then requant + pool.
      kernels::Conv2dParams raw = f->conv;
      raw.out_type = kernels::DType::i32;
      if (!node.requant.minus_one && host::host_conv2d_supports(raw)) {
        k.packed.push_back(host::pack_conv2d(raw, weights(), isa));
        scratch = host::host_conv2d_scratch_bytes(k.packed.back());
        const auto map_bytes =
            static_cast<uint32_t>(static_cast<std::size_t>(raw.out_h) * raw.out_w * raw.out_c * 4);
        const OperandRef map{Space::host, static_cast<uint32_t>(maps_bytes), map_bytes};
        maps_bytes += align64(map_bytes);
        KernelCall conv = call;
        conv.name = "host_conv2d";
        conv.fn = kernels::host_conv2d_call;
        conv.prepared = &k.packed.back();
        conv.operand(Operand::weights) = OperandRef{};
        conv.operand(Operand::rq_mul) = conv.operand(Operand::rq_add) = OperandRef{};
        conv.operand(Operand::out) = map;
        conv.operand(Operand::scratch) = OperandRef{Space::host, 0, 0};
        maps.push_back({t.calls.size(), Operand::out});
        t.calls.push_back(conv);
        call.name = "conv2d_maxpool_from_acc_ho";
        call.fn = kernels::conv2d_maxpool_from_acc_call;
        call.operand(Operand::weights) = OperandRef{};
        call.operand(Operand::in) = map;
        maps.push_back({t.calls.size(), Operand::in});
        t.calls.push_back(call);
        per_thread = std::max(per_thread, align64(scratch));
        continue;
      }
      scratch = kernels::conv2d_maxpool_scratch_bytes(*f);
    }
    if (scratch > 0) call.operand(Operand::scratch) = OperandRef{Space::host, 0, 0};
    t.calls.push_back(call);
    per_thread = std::max(per_thread, align64(scratch));
  }
  t.node_begin.push_back(t.calls.size());

  // Every scratch operand: the same per-thread slices at the start (calls
  // run one after the other).
  const std::size_t scratch_bytes = per_thread * static_cast<std::size_t>(cores);
  for (KernelCall& c : t.calls) {
    if (c.operand(Operand::scratch).present()) {
      c.operand(Operand::scratch) =
          OperandRef{Space::host, 0, static_cast<uint32_t>(scratch_bytes)};
      c.scratch_per_core = static_cast<uint32_t>(per_thread);
    }
  }
  for (const Map& m : maps)
    t.calls[m.call].operand(m.operand).offset += static_cast<uint32_t>(scratch_bytes);
  k.host_bytes = scratch_bytes + maps_bytes;
  return k;
}

}  // namespace wren::runtime
