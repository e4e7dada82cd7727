// The plan executor: load + verify, bind, run — the TFLite Micro phases.
//
//   Executor ex(load_plan_file("net.wplan"), {.mode = ExecMode::emulate});  // the plan's cores
//   const RunResult& r = ex.run(input_bytes);   // r.outputs: the network's int32 outputs
//
// Phases:
// - Construction verifies the plan (flatbuffers Verifier, identifier, schema
//   version: plan_reader.h), binds it (plan_binding.h: every offset, size,
//   kernel id and params checked, one-line Error(invalid_plan) otherwise),
//   allocates everything the run needs (arenas of the target's sizes, the
//   cluster team, the DMA engine, host-kernel scratch and packed weights,
//   the result buffers) and, in emulate mode, copies each weights segment
//   to its level (fast mode reads them from the blob).
// - run() allocates nothing: it copies the input into its L2 tensor and
//   executes the nodes; the result it returns lives in the executor and is
//   overwritten by the next run().
//
// Modes, same bits (and the same bits as ir::run_reference):
// - emulate: what the plan says, tile by tile. Per node: its L3 -> L2 weight
//   prefetch is issued before the previous node runs and waited for before
//   the node starts; per tile: wait for its dma_in, issue the next tile's
//   dma_in (double buffering: when it writes none of this tile's buffers,
//   else after this tile's dma_out), fork the emulated cores on the tile's
//   kernel (core i gets im2col scratch at offset + i * bytes_per_core), then
//   issue its dma_out; a tile whose output buffer the previous tile's
//   dma_out still reads waits for that copy first, and every tile has the
//   dma_out of the tile two before it (the same half of the double buffer)
//   completed; the node ends when all its transfers completed.
//   Checked mode (ExecOptions::checked) poisons L1 before every node and,
//   around every kernel call, turns all of L1 outside the live buffers (this
//   tile's, the next tile's and the previous tile's output still being
//   copied out) into guard zones that must be unchanged afterwards.
// - fast: whole layers (the node params) on their L2 tensors, one kernel call
//   per layer across `host_threads` threads; dense convolutions use
//   kernels::host (AVX-512 VNNI / AVX2 / portable, best the CPU has), the
//   rest the plan's cluster kernel.
// Both modes run the entries of a kernel table built at construction
// (kernel_table.h: a call per tile, or one or two per layer).
// In both modes a kernel call with little work (under ~128k MAC or the
// equivalent) runs all its core ids on the calling thread: waking another
// host thread would cost more than it saves. Results do not change.
//
// Counters per layer: DMA bytes/transfers/rows per direction as the DMA
// engine performed them (the L3 -> L2 prefetch of a node, which runs during
// the previous node, is counted for the node it feeds), kernel calls (forks)
// and MACs executed. In emulate mode they equal the plan's figures (report.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "wren/kernels/host/conv2d_host.h"
#include "wren/runtime/cluster_team.h"
#include "wren/runtime/dma.h"
#include "wren/runtime/dma_counters.h"
#include "wren/runtime/kernel_table.h"
#include "wren/runtime/memory.h"
#include "wren/runtime/plan_binding.h"
#include "wren/schema/plan_reader.h"

namespace wren::runtime {

enum class ExecMode : uint8_t { emulate, fast };
const char* exec_mode_name(ExecMode mode);
std::optional<ExecMode> exec_mode_from_name(const std::string& name);

struct ExecOptions {
  ExecMode mode = ExecMode::emulate;
  // Emulated cluster cores (emulate), 1..the plan's target cores; 0 = the
  // plan's target cores (Executor::options() holds the value used).
  int cores = 0;
  // Host threads running them; 0 = min(cores, hardware threads) (fast: the
  // plan's target cores in place of `cores`).
  int host_threads = 0;
  bool checked = false;  // poison + guard zones (emulate)
  uint32_t poison_seed = Memories::kDefaultPoisonSeed;
  bool keep_layer_outputs = false;  // RunResult::layers holds every node's output
  // emulate: DmaOptions::worker_min_bytes of the DMA engine. By default the
  // waiting thread performs every transfer: the plan's one DMA FIFO puts a
  // node's L3 prefetch before its first tile's dma_in, so the worker could
  // not overlap it with compute and its hand-offs cost 0.05-0.5 ms per
  // inference on a 2-vCPU host. 0 = the worker performs every transfer.
  uint64_t dma_worker_min_bytes = DmaOptions::kWaitersOnly;
  // The SIMD level of the kernels (kernels/isa.h), both modes; default: the
  // best this CPU has. Every level gives the same bits.
  std::optional<kernels::host::Isa> isa = std::nullopt;
};

struct LayerCounters {
  std::string name;
  DmaCounters dma;
  uint64_t kernel_calls = 0;
  uint64_t macs = 0;
};

struct LayerOutput {
  std::string name;  // the node's name
  int h = 0, w = 0, c = 0;
  kernels::DType dtype = kernels::DType::u8;
  std::vector<int32_t> values;  // HWC
  int copies = 1;               // stored channels per logical one (c counts them all)
};

struct RunResult {
  std::vector<int32_t> outputs;         // all network outputs, concatenated, in plan order
  std::vector<LayerOutput> layers;      // when ExecOptions::keep_layer_outputs
  std::vector<LayerCounters> counters;  // one per node
};

class Executor {
 public:
  Executor(LoadedPlan plan, const ExecOptions& options);
  // Reads and verifies the file first.
  Executor(const std::filesystem::path& plan_file, const ExecOptions& options);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  // `input` must hold exactly the input tensor's bytes (HWC, its dtype);
  // Error(invalid_data) otherwise.
  const RunResult& run(std::span<const std::byte> input);

  const BoundPlan& plan() const { return bound_; }
  // The verified plan file it was built from (post nodes, target text).
  const LoadedPlan& loaded_plan() const { return plan_; }
  const ExecOptions& options() const { return options_; }
  const BoundTensor& input_tensor() const {
    return bound_.tensors[static_cast<std::size_t>(bound_.input)];
  }
  // The SIMD level the kernels run at.
  kernels::host::Isa isa() const { return isa_; }

 private:
  void run_emulate();
  void run_fast();
  void guard_tile(const BoundNode& node, std::size_t tile_index, bool next_in_flight);
  void collect(std::size_t node_index);

  LoadedPlan plan_;
  ExecOptions options_;
  Memories memories_;
  BoundPlan bound_;
  kernels::host::Isa isa_ = kernels::host::Isa::portable;
  std::unique_ptr<ClusterTeam> team_;
  std::unique_ptr<DmaEngine> dma_;
  KernelTable kernels_;
  std::vector<kernels::host::PackedConv2d> packed_;  // fast: the table's prepared weights
  std::vector<std::byte> host_;                      // fast: Space::host (scratch, conv maps)
  SpaceBases bases_{};
  std::vector<BufferRange> live_;  // checked mode: guard() argument, reserved at bind
  std::byte* l2_ = nullptr;
  std::byte* l3_ = nullptr;
  // Where a tensor's bytes are (L2 or L3, host-addressable in both modes).
  std::byte* tensor_bytes(const BoundTensor& t) const {
    return (t.level == MemLevel::l3 ? l3_ : l2_) + t.offset;
  }
  // A band's L3 -> L2 loads (before its first tile) and, for the band
  // before it, L2 -> L3 stores; counts the loads into `band_loads`.
  void band_transition(const BoundNode& node, std::size_t band, DmaCounters& band_loads);
  RunResult result_;
};

}  // namespace wren::runtime
