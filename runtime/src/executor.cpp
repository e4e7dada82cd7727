// The executor's phases shared by both modes: construction (bind, the
// kernel table, allocation, constants to their levels) and run() around the
// mode's node loop (executor_emulate.cpp, executor_fast.cpp).
#include "wren/runtime/executor.h"

#include <algorithm>
#include <cstring>
#include <thread>

#include "wren/base/error.h"

namespace wren::runtime {

namespace host = kernels::host;
using kernels::DType;

namespace {

int32_t element(const std::byte* base, DType type, std::size_t i) {
  switch (type) {
    case DType::u8: return static_cast<int32_t>(reinterpret_cast<const uint8_t*>(base)[i]);
    case DType::i8: return static_cast<int32_t>(reinterpret_cast<const int8_t*>(base)[i]);
    case DType::i32: {
      int32_t v;
      std::memcpy(&v, base + i * 4, 4);
      return v;
    }
  }
  return 0;
}

void read_tensor(const std::byte* base, const BoundTensor& t, int32_t* out) {
  const std::size_t n = static_cast<std::size_t>(t.h) * t.w * t.c;
  for (std::size_t i = 0; i < n; ++i) out[i] = element(base, t.dtype, i);
}

// Fast mode's host threads: as asked, else the hardware's, at most the
// plan's cores.
int fast_threads(int requested, int plan_cores) {
  if (requested > 0) return std::min(requested, ClusterTeam::kMaxCores);
  const unsigned hw = std::thread::hardware_concurrency();
  return std::clamp(static_cast<int>(hw == 0 ? 1 : hw), 1, plan_cores);
}

// Fast mode's shares per layer: with several threads, more shares than
// threads, taken in turn, so that a thread the host schedules late (a
// 2-vCPU VM shared with other jobs) finds the others have taken its part
// instead of the caller waiting for it (see ClusterTeam::fork_independent).
int fast_shares(int threads) {
  return threads == 1 ? 1 : std::max(threads, ClusterTeam::kMaxCores);
}

}  // namespace

const char* exec_mode_name(ExecMode mode) {
  return mode == ExecMode::fast ? "fast" : "emulate";
}

std::optional<ExecMode> exec_mode_from_name(const std::string& name) {
  if (name == "emulate") return ExecMode::emulate;
  if (name == "fast") return ExecMode::fast;
  return std::nullopt;
}

Executor::Executor(const std::filesystem::path& plan_file, const ExecOptions& options)
    : Executor(load_plan_file(plan_file), options) {}

Executor::Executor(LoadedPlan plan, const ExecOptions& options)
    : plan_(std::move(plan)),
      options_(options),
      memories_(plan_arena_sizes(plan_), options.checked ? CheckMode::checked : CheckMode::off,
                options.poison_seed) {
  const bool emulate = options_.mode == ExecMode::emulate;
  const int plan_cores = plan_target_cores(plan_);
  if (options_.cores == 0) options_.cores = plan_cores;
  if (options_.cores < 1 || options_.cores > ClusterTeam::kMaxCores) {
    fail(ErrorCode::invalid_config, "executor: {} cores requested, expected 1..{}", options_.cores,
         ClusterTeam::kMaxCores);
  }
  if (options_.host_threads < 0) {
    fail(ErrorCode::invalid_config, "executor: {} host threads requested", options_.host_threads);
  }
  bound_ = bind_plan(plan_, BindOptions{emulate ? options_.cores : 1}, memories_);
  std::byte* const l1 = memories_.bytes(MemLevel::l1, 0, bound_.arenas.l1_bytes).data();
  l2_ = memories_.bytes(MemLevel::l2, 0, bound_.arenas.l2_bytes).data();
  l3_ = memories_.bytes(MemLevel::l3, 0, bound_.arenas.l3_bytes).data();

  // Constant data to its level (L3-resident segments reach L2 by prefetch).
  // Fast mode reads every constant from the blob in place.
  for (const BoundNode& node : bound_.nodes) {
    if (!emulate) break;
    const BoundSegment& s = node.segment;
    if (!s.present) continue;
    std::memcpy(memories_.bytes(s.level, s.level_offset, s.bytes).data(),
                bound_.weights.data() + s.blob_offset, s.bytes);
  }

  isa_ = options_.isa.value_or(host::best_isa());
  if (!host::isa_supported(isa_)) {
    fail(ErrorCode::invalid_config, "executor: ISA {} is not supported by this CPU",
         host::isa_name(isa_));
  }
  bases_[static_cast<std::size_t>(Space::l1)] = l1;
  bases_[static_cast<std::size_t>(Space::l2)] = l2_;
  bases_[static_cast<std::size_t>(Space::l3)] = l3_;
  // Kernels only read the blob (no operand in Space::weights is written).
  bases_[static_cast<std::size_t>(Space::weights)] =
      const_cast<std::byte*>(reinterpret_cast<const std::byte*>(bound_.weights.data()));
  if (emulate) {
    team_ = std::make_unique<ClusterTeam>(options_.cores, options_.host_threads);
    dma_ = std::make_unique<DmaEngine>(memories_, DmaOptions{options_.dma_worker_min_bytes});
    live_.reserve(3 * kNumBufferKinds);
    kernels_ = tile_kernel_table(bound_);
  } else {
    const int threads = fast_threads(options_.host_threads, plan_cores);
    const int shares = fast_shares(threads);
    team_ = std::make_unique<ClusterTeam>(shares, threads);
    LayerKernels layers = layer_kernel_table(bound_, isa_, shares);
    kernels_ = std::move(layers.table);
    packed_ = std::move(layers.packed);
    host_.resize(layers.host_bytes + 64);
    std::byte* base = host_.data();
    base += (64 - reinterpret_cast<uintptr_t>(base) % 64) % 64;
    bases_[static_cast<std::size_t>(Space::host)] = base;
  }

  // Result buffers.
  std::size_t n_out = 0;
  for (int id : bound_.outputs) {
    const BoundTensor& t = bound_.tensors[static_cast<std::size_t>(id)];
    n_out += static_cast<std::size_t>(t.h) * t.w * t.c;
  }
  result_.outputs.assign(n_out, 0);
  for (const BoundNode& node : bound_.nodes) {
    result_.counters.push_back(LayerCounters{node.name, {}, 0, 0});
    if (options_.keep_layer_outputs) {
      const BoundTensor& t = bound_.tensors[static_cast<std::size_t>(node.output)];
      result_.layers.push_back(
          LayerOutput{node.name, t.h, t.w, t.c, t.dtype,
                      std::vector<int32_t>(static_cast<std::size_t>(t.h) * t.w * t.c), t.copies});
    }
  }
}

Executor::~Executor() = default;

const RunResult& Executor::run(std::span<const std::byte> input) {
  const BoundTensor& in = input_tensor();
  if (input.size() != in.bytes) {
    fail(ErrorCode::invalid_data,
         "plan '{}': input of {} bytes, the input tensor '{}' ({}x{}x{} {}) needs {}",
         bound_.model_name, input.size(), in.name, in.h, in.w, in.c, kernels::dtype_name(in.dtype),
         in.bytes);
  }
  std::memcpy(tensor_bytes(in), input.data(), input.size());
  for (LayerCounters& c : result_.counters) c = LayerCounters{std::move(c.name), {}, 0, 0};
  if (options_.mode == ExecMode::emulate) {
    run_emulate();
  } else {
    run_fast();
  }
  int32_t* out = result_.outputs.data();
  for (int id : bound_.outputs) {
    const BoundTensor& t = bound_.tensors[static_cast<std::size_t>(id)];
    read_tensor(tensor_bytes(t), t, out);
    out += static_cast<std::size_t>(t.h) * t.w * t.c;
  }
  return result_;
}

void Executor::collect(std::size_t node_index) {
  if (!options_.keep_layer_outputs) return;
  const BoundTensor& t = bound_.tensors[static_cast<std::size_t>(bound_.nodes[node_index].output)];
  read_tensor(tensor_bytes(t), t, result_.layers[node_index].values.data());
}

}  // namespace wren::runtime
