// The kernel call table: every kernel call of a bound plan as one uniform
// entry {fn, params, operands}, built once after binding. The emulate and
// fast executors run nothing else, and the entries say all a code generator
// needs: which kernel (id and name), its params, and which bytes of which
// memory it reads and writes.
//
//   KernelTable t = tile_kernel_table(bound);                 // emulate: a call per tile
//   run_kernel_call(team, t.node(3)[tile], bases, isa);
//
// Entries point into the BoundPlan they were built from (params), which must
// outlive the table and stay unchanged.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "wren/kernels/host/conv2d_host.h"
#include "wren/kernels/kernel_call.h"
#include "wren/runtime/cluster_team.h"
#include "wren/runtime/plan_binding.h"

namespace wren::runtime {

// Where an operand lives: the emulated L1 or L2, the plan's weights blob
// (fast mode reads constants in place), or host memory the executor owns.
enum class Space : uint8_t { none, l1, l2, weights, host, l3 };
inline constexpr int kNumSpaces = 6;

// An operand's role, i.e. the kernels::KernelBuffers field it fills.
enum class Operand : uint8_t { in, in2, weights, bias, acc_in, rq_mul, rq_add, out, scratch };
inline constexpr int kNumOperands = 9;
const char* operand_name(Operand o);
// out and scratch are written; every other operand is only read.
constexpr bool operand_is_written(Operand o) {
  return o == Operand::out || o == Operand::scratch;
}

struct OperandRef {
  Space space = Space::none;
  uint32_t offset = 0;  // in its space
  uint32_t bytes = 0;   // scratch: for all cores

  bool present() const { return space != Space::none; }
};

struct KernelCall {
  std::string_view name;  // the function: kKernelTable's name or a host kernel's
  kernels::KernelId id = kernels::KernelId::count;  // the plan's kernel it runs or stands for
  kernels::KernelFn fn = nullptr;
  const kernels::KernelParams* params = nullptr;
  std::array<OperandRef, kNumOperands> operands{};
  uint32_t scratch_per_core = 0;  // core i's scratch at scratch.offset + i * this
  // Requantization scalars; the arrays are the rq_mul / rq_add operands.
  int rq_shift = 0;
  int32_t rq_lo = 0, rq_hi = 255;
  bool rq_per_channel = true;
  bool rq_minus_one = false;       // divisor 2^rq_shift - 1
  const void* prepared = nullptr;  // host kernels: their packed weights
  // Multiply-accumulates or their equivalent: under ~128k the call runs on
  // the calling thread alone (kernel_work_ops()).
  uint64_t work_ops = 0;

  const OperandRef& operand(Operand o) const { return operands[static_cast<std::size_t>(o)]; }
  OperandRef& operand(Operand o) { return operands[static_cast<std::size_t>(o)]; }
};

struct KernelTable {
  std::vector<KernelCall> calls;
  std::vector<std::size_t> node_begin;  // node i: calls [node_begin[i], node_begin[i + 1])

  std::span<const KernelCall> node(std::size_t i) const {
    return std::span<const KernelCall>(calls).subspan(node_begin[i],
                                                      node_begin[i + 1] - node_begin[i]);
  }
};

// Work of a kernel call on `params` in MACs (pooling: one per window
// element; add: 4 per element, measured on the host kernels).
uint64_t kernel_work_ops(const kernels::KernelParams& params);

// A call of the plan's kernel `id` on `params` (no operands yet).
KernelCall plan_kernel_call(kernels::KernelId id, const kernels::KernelParams& params);

// Emulate mode: one call per tile (node i's tiles in order), operands in L1.
KernelTable tile_kernel_table(const BoundPlan& plan);

// Fast mode: whole layers on their L2 tensors and the weights blob, one call
// per node, two for a fused conv + pool on the host convolution (the int32
// map in host memory, then requant + pool). Dense convolutions run the
// host's packed SIMD convolution (kernels/host), packed here.
struct LayerKernels {
  KernelTable table;
  std::vector<kernels::host::PackedConv2d> packed;  // the entries' prepared weights
  std::size_t host_bytes = 0;  // bytes of the host space the entries address (64-aligned base)
};
// `cores`: the team's core ids (the shares of a layer), one scratch slice each.
LayerKernels layer_kernel_table(const BoundPlan& plan, kernels::Isa isa, int cores);

// Base address of every space (none: nullptr).
using SpaceBases = std::array<std::byte*, kNumSpaces>;

// Forks the team's cores on `call` (fork_independent: core i computes its
// share), with the calling thread alone for little work.
void run_kernel_call(ClusterTeam& team, const KernelCall& call, const SpaceBases& bases,
                     kernels::Isa isa);

}  // namespace wren::runtime
