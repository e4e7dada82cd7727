#include "wren/runtime/executor.h"

#include <algorithm>
#include <cstring>
#include <thread>

#include "wren/base/error.h"
#include "wren/kernels/add.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/conv2d_maxpool.h"
#include "wren/kernels/linear.h"
#include "wren/kernels/pool.h"

namespace wren::runtime {

namespace host = kernels::host;
using kernels::DType;
using kernels::KernelId;

struct Executor::FastNode {
  std::optional<host::PackedConv2d> packed;  // dense convolutions (conv2d_maxpool: its conv)
  std::vector<int32_t> acc_map;              // conv2d_maxpool: the conv's raw accumulators
};

namespace {

constexpr std::size_t align64(std::size_t v) {
  return (v + 63) / 64 * 64;
}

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

void read_tensor(const std::byte* l2, const BoundTensor& t, int32_t* out) {
  const std::size_t n = static_cast<std::size_t>(t.h) * t.w * t.c;
  for (std::size_t i = 0; i < n; ++i) out[i] = element(l2 + t.offset, t.dtype, i);
}

// Kernels with less work than this run on the calling thread alone: waking
// a host thread costs more (5-50 us on a small VM) than it saves.
constexpr uint64_t kParallelMinOps = 128 * 1024;

// Work of one kernel call in multiply-accumulates or their equivalent (an
// add element costs about 4, measured on the host kernels).
uint64_t work_ops(const KernelParams& params) {
  if (const auto* c = std::get_if<kernels::Conv2dParams>(&params))
    return static_cast<uint64_t>(c->macs());
  if (const auto* p = std::get_if<kernels::Pool2dParams>(&params)) {
    return uint64_t{static_cast<uint32_t>(p->out_h)} * static_cast<uint32_t>(p->out_w) *
           static_cast<uint32_t>(p->c) * static_cast<uint32_t>(p->k_h * p->k_w);
  }
  if (const auto* f = std::get_if<kernels::Conv2dMaxpoolParams>(&params))
    return static_cast<uint64_t>(f->macs());
  if (const auto* a = std::get_if<kernels::AddParams>(&params))
    return 4 * uint64_t{static_cast<uint32_t>(a->pixels)} * static_cast<uint32_t>(a->c);
  const auto& l = std::get<kernels::LinearParams>(params);
  return uint64_t{static_cast<uint32_t>(l.in_features)} * static_cast<uint32_t>(l.out_features);
}

int threads_for(const ClusterTeam& team, const KernelParams& params) {
  return work_ops(params) >= kParallelMinOps ? team.host_threads() : 1;
}

int fast_threads(int requested) {
  if (requested > 0) return std::min(requested, ClusterTeam::kMaxCores);
  const unsigned hw = std::thread::hardware_concurrency();
  return std::clamp(static_cast<int>(hw == 0 ? 1 : hw), 1, ClusterTeam::kMaxCores);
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
  if (options_.cores < 1 || options_.cores > ClusterTeam::kMaxCores) {
    fail(ErrorCode::invalid_config, "executor: {} cores requested, expected 1..{}", options_.cores,
         ClusterTeam::kMaxCores);
  }
  if (options_.host_threads < 0) {
    fail(ErrorCode::invalid_config, "executor: {} host threads requested", options_.host_threads);
  }
  bound_ = bind_plan(plan_, BindOptions{emulate ? options_.cores : 1}, memories_);
  l1_ = memories_.bytes(MemLevel::l1, 0, bound_.arenas.l1_bytes).data();
  l2_ = memories_.bytes(MemLevel::l2, 0, bound_.arenas.l2_bytes).data();

  // Constant data to its level (L3-resident segments reach L2 by prefetch).
  for (const BoundNode& node : bound_.nodes) {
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
  if (emulate) {
    team_ = std::make_unique<ClusterTeam>(options_.cores, options_.host_threads);
    dma_ = std::make_unique<DmaEngine>(memories_, DmaOptions{options_.dma_worker_min_bytes});
    live_.reserve(3 * kNumBufferKinds);
  } else {
    const int threads = fast_threads(options_.host_threads);
    team_ = std::make_unique<ClusterTeam>(threads, threads);
    fast_.resize(bound_.nodes.size());
    for (std::size_t i = 0; i < bound_.nodes.size(); ++i) {
      const BoundNode& node = bound_.nodes[i];
      std::size_t scratch = 0;
      if (const auto* p = std::get_if<kernels::Conv2dParams>(&node.params)) {
        if (host::host_conv2d_supports(*p)) {
          const auto* w = reinterpret_cast<const int8_t*>(
              bound_.weights.data() + node.segment.blob_offset + node.segment.weights_offset);
          fast_[i].packed = host::pack_conv2d(*p, w, isa_);
          scratch = host::host_conv2d_scratch_bytes(*fast_[i].packed);
        } else {
          scratch = kernels::conv2d_scratch_bytes(node.kernel, *p);
        }
      } else if (const auto* f = std::get_if<kernels::Conv2dMaxpoolParams>(&node.params)) {
        // The SIMD convolution to int32 over the whole map, then requant + pool.
        kernels::Conv2dParams raw = f->conv;
        raw.out_type = DType::i32;
        if (host::host_conv2d_supports(raw)) {
          const auto* w = reinterpret_cast<const int8_t*>(
              bound_.weights.data() + node.segment.blob_offset + node.segment.weights_offset);
          fast_[i].packed = host::pack_conv2d(raw, w, isa_);
          fast_[i].acc_map.resize(static_cast<std::size_t>(raw.out_h) * raw.out_w * raw.out_c);
          scratch = host::host_conv2d_scratch_bytes(*fast_[i].packed);
        } else {
          scratch = kernels::conv2d_maxpool_scratch_bytes(*f);
        }
      }
      fast_scratch_per_thread_ = std::max(fast_scratch_per_thread_, align64(scratch));
    }
    fast_scratch_.resize(fast_scratch_per_thread_ * static_cast<std::size_t>(threads) + 64);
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
                      std::vector<int32_t>(static_cast<std::size_t>(t.h) * t.w * t.c)});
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
  std::memcpy(l2_ + in.offset, input.data(), input.size());
  for (LayerCounters& c : result_.counters) c = LayerCounters{std::move(c.name), {}, 0, 0};
  if (options_.mode == ExecMode::emulate) {
    run_emulate();
  } else {
    run_fast();
  }
  int32_t* out = result_.outputs.data();
  for (int id : bound_.outputs) {
    const BoundTensor& t = bound_.tensors[static_cast<std::size_t>(id)];
    read_tensor(l2_, t, out);
    out += static_cast<std::size_t>(t.h) * t.w * t.c;
  }
  return result_;
}

void Executor::collect(std::size_t node_index) {
  if (!options_.keep_layer_outputs) return;
  const BoundTensor& t = bound_.tensors[static_cast<std::size_t>(bound_.nodes[node_index].output)];
  read_tensor(l2_, t, result_.layers[node_index].values.data());
}

void Executor::run_emulate() {
  DmaEngine& dma = *dma_;
  // Prologue: the first node's weights prefetch (nothing runs before it).
  DmaCounters before = dma.counters();
  dma.issue(bound_.nodes.front().l3_prefetch);
  dma.wait_all();
  DmaCounters after = dma.counters();
  DmaDirectionCounts l3_for_next = (after - before).at(MemLevel::l3, MemLevel::l2);

  for (std::size_t ni = 0; ni < bound_.nodes.size(); ++ni) {
    const BoundNode& node = bound_.nodes[ni];
    LayerCounters& counters = result_.counters[ni];
    before = after;
    const uint64_t forks_before = team_->fork_count();
    // The next node's weights stream in while this one computes.
    if (ni + 1 < bound_.nodes.size()) dma.issue(bound_.nodes[ni + 1].l3_prefetch);
    if (memories_.checked()) memories_.poison(MemLevel::l1, 0, bound_.arenas.l1_bytes);
    const std::span<const DmaTransfer> transfers = node.tile_transfers;
    const auto dma_in = [&](const BoundTile& t) {
      return dma.issue(transfers.subspan(t.dma_in_begin, t.dma_in_count));
    };
    DmaId next_in = dma_in(node.tiles[0]);
    // The dma_out ids of the previous tile and of the one before it.
    DmaId last_out{}, older_out{};
    for (std::size_t ti = 0; ti < node.tiles.size(); ++ti) {
      const BoundTile& tile = node.tiles[ti];
      if (next_in.value != 0) dma.wait(next_in);
      if (tile.wait_previous_out && last_out.value != 0) dma.wait(last_out);
      // Tile ti - 2 used the same half of a double buffer: its output must be
      // out before this tile writes. The FIFO usually finished it already
      // (this tile's dma_in came after it); a tile without dma_in needs it.
      if (older_out > next_in) dma.wait(older_out);
      next_in = DmaId{};
      const BoundTile* following = ti + 1 < node.tiles.size() ? &node.tiles[ti + 1] : nullptr;
      const bool early = following != nullptr && following->dma_in_early;
      if (early) next_in = dma_in(*following);
      if (memories_.checked()) guard_tile(node, ti, early);
      run_tile(node, ni, ti);
      if (memories_.checked()) {
        try {
          memories_.verify_guards(MemLevel::l1, node.name);
        } catch (const Error& e) {
          fail(e.code(), "node {} tile {}: {}", ni, ti, e.what());
        }
      }
      counters.macs += tile.macs;
      const DmaId out = dma.issue(transfers.subspan(tile.dma_out_begin, tile.dma_out_count));
      older_out = last_out;
      if (out.value != 0) last_out = out;
      if (following != nullptr && !early) next_in = dma_in(*following);
    }
    dma.wait_all();
    if (memories_.checked()) memories_.clear_guards(MemLevel::l1);
    after = dma.counters();
    counters.dma = after - before;
    // This window's L3 traffic was the next node's prefetch.
    const DmaDirectionCounts l3_here = counters.dma.at(MemLevel::l3, MemLevel::l2);
    counters.dma.at(MemLevel::l3, MemLevel::l2) = l3_for_next;
    l3_for_next = l3_here;
    counters.kernel_calls = team_->fork_count() - forks_before;
    collect(ni);
  }
}

void Executor::guard_tile(const BoundNode& node, std::size_t ti, bool next_in_flight) {
  live_.clear();
  const auto add = [&](const BoundTile& t) {
    for (const BoundBuffer& b : t.buffers) {
      if (b.present && b.bytes > 0) live_.push_back(BufferRange{b.offset, b.bytes});
    }
  };
  add(node.tiles[ti]);
  if (next_in_flight) add(node.tiles[ti + 1]);
  if (ti > 0) {
    // The previous tile's output may still be on its way to L2.
    const BoundBuffer& out = node.tiles[ti - 1].buffer(BufferKind::output);
    if (out.present && out.bytes > 0) live_.push_back(BufferRange{out.offset, out.bytes});
  }
  memories_.guard(MemLevel::l1, live_);
}

void Executor::run_tile(const BoundNode& node, std::size_t, std::size_t ti) {
  const BoundTile& tile = node.tiles[ti];
  std::byte* const l1 = l1_;
  const auto at = [&](BufferKind kind) -> std::byte* {
    const BoundBuffer& b = tile.buffer(kind);
    return b.present ? l1 + b.offset : nullptr;
  };
  const auto requant = [&]() {
    kernels::RequantView rq;
    if (tile.requant_channels == 0) return rq;
    const auto* mul = reinterpret_cast<const int64_t*>(at(BufferKind::requant));
    rq.mul = mul;
    rq.add = mul + tile.requant_channels;
    rq.shift = node.requant.shift, rq.lo = node.requant.lo, rq.hi = node.requant.hi;
    rq.per_channel = node.requant.channels > 1;
    return rq;
  };
  ClusterTeam& team = *team_;
  const int cores = team.num_cores();
  const int threads = threads_for(team, tile.params);
  switch (node.op) {
    case kernels::OpKind::conv2d: {
      const auto& p = std::get<kernels::Conv2dParams>(tile.params);
      kernels::Conv2dData d;
      d.in = at(BufferKind::input);
      d.weights = reinterpret_cast<const int8_t*>(at(BufferKind::weights));
      d.acc_in =
          tile.in_ch_first ? nullptr : reinterpret_cast<const int32_t*>(at(BufferKind::psum));
      d.out = tile.in_ch_last ? at(BufferKind::output) : at(BufferKind::psum);
      d.rq = requant();
      const kernels::Conv2dKernelFn fn = kernels::conv2d_kernel(node.kernel);
      const BoundBuffer& scratch = tile.buffer(BufferKind::im2col);
      team.fork_independent(
          [&](int core) {
            kernels::KernelCtx ctx{core, cores, {}, isa_};
            if (scratch.present) {
              ctx.scratch = {
                  l1 + scratch.offset + static_cast<std::size_t>(core) * scratch.bytes_per_core,
                  scratch.bytes_per_core};
            }
            fn(ctx, p, d);
          },
          threads);
      break;
    }
    case kernels::OpKind::conv2d_maxpool: {
      const auto& p = std::get<kernels::Conv2dMaxpoolParams>(tile.params);
      const kernels::Conv2dMaxpoolData d{at(BufferKind::input),
                                         reinterpret_cast<const int8_t*>(at(BufferKind::weights)),
                                         requant(), at(BufferKind::output)};
      const BoundBuffer& scratch = tile.buffer(BufferKind::im2col);
      team.fork_independent(
          [&](int core) {
            kernels::conv2d_maxpool_co(
                {core,
                 cores,
                 {l1 + scratch.offset + static_cast<std::size_t>(core) * scratch.bytes_per_core,
                  scratch.bytes_per_core},
                 isa_},
                p, d);
          },
          threads);
      break;
    }
    case kernels::OpKind::maxpool: {
      const auto& p = std::get<kernels::Pool2dParams>(tile.params);
      const void* in = at(BufferKind::input);
      void* out = at(BufferKind::output);
      team.fork_independent(
          [&](int core) {
            kernels::maxpool_ho({core, cores, {}, isa_}, p, in, out);
          },
          threads);
      break;
    }
    case kernels::OpKind::avgpool: {
      const auto& p = std::get<kernels::Pool2dParams>(tile.params);
      const kernels::RequantView rq = requant();
      const void* in = at(BufferKind::input);
      void* out = at(BufferKind::output);
      team.fork_independent(
          [&](int core) {
            kernels::avgpool_ho({core, cores, {}, isa_}, p, rq, in, out);
          },
          threads);
      break;
    }
    case kernels::OpKind::add: {
      const auto& p = std::get<kernels::AddParams>(tile.params);
      const void* in1 = at(BufferKind::input);
      const void* in2 = at(BufferKind::input2);
      void* out = at(BufferKind::output);
      team.fork_independent(
          [&](int core) {
            kernels::add_howo({core, cores, {}, isa_}, p, in1, in2, out);
          },
          threads);
      break;
    }
    case kernels::OpKind::linear: {
      const auto& p = std::get<kernels::LinearParams>(tile.params);
      kernels::LinearData d;
      d.in = at(BufferKind::input);
      d.weights = reinterpret_cast<const int8_t*>(at(BufferKind::weights));
      d.bias = reinterpret_cast<const int32_t*>(at(BufferKind::bias));
      d.rq = requant();
      d.out = at(BufferKind::output);
      team.fork_independent(
          [&](int core) {
            kernels::linear_co({core, cores, {}, isa_}, p, d);
          },
          threads);
      break;
    }
  }
}

void Executor::run_fast() {
  ClusterTeam& team = *team_;
  const int threads = team.num_cores();
  std::byte* scratch_base = fast_scratch_.data();
  scratch_base += (64 - reinterpret_cast<uintptr_t>(scratch_base) % 64) % 64;
  const std::size_t per_thread = fast_scratch_per_thread_;
  const uint8_t* blob = bound_.weights.data();
  for (std::size_t ni = 0; ni < bound_.nodes.size(); ++ni) {
    const BoundNode& node = bound_.nodes[ni];
    const uint64_t forks_before = team.fork_count();
    const int threads_here = threads_for(team, node.params);
    const auto tensor = [&](int id) {
      return l2_ + bound_.tensors[static_cast<std::size_t>(id)].offset;
    };
    const void* in = tensor(node.inputs[0]);
    void* out = tensor(node.output);
    const BoundSegment& seg = node.segment;
    const uint8_t* seg_base = blob + seg.blob_offset;
    kernels::RequantView rq;
    if (node.requant.present) {
      rq.mul = reinterpret_cast<const int64_t*>(seg_base + seg.mul_offset);
      rq.add = reinterpret_cast<const int64_t*>(seg_base + seg.add_offset);
      rq.shift = node.requant.shift, rq.lo = node.requant.lo, rq.hi = node.requant.hi;
      rq.per_channel = node.requant.channels > 1;
    }
    const auto* weights = reinterpret_cast<const int8_t*>(seg_base + seg.weights_offset);
    const auto slice = [&](int core) {
      return std::span<std::byte>(scratch_base + static_cast<std::size_t>(core) * per_thread,
                                  per_thread);
    };
    switch (node.op) {
      case kernels::OpKind::conv2d: {
        const auto& p = std::get<kernels::Conv2dParams>(node.params);
        kernels::Conv2dData d;
        d.in = in, d.weights = weights, d.rq = rq, d.out = out;
        if (fast_[ni].packed) {
          const host::PackedConv2d& packed = *fast_[ni].packed;
          team.fork_independent(
              [&](int core) {
                host::host_conv2d({core, threads, slice(core), isa_}, packed, d);
              },
              threads_here);
        } else {
          const kernels::Conv2dKernelFn fn = kernels::conv2d_kernel(node.kernel);
          team.fork_independent(
              [&](int core) {
                fn({core, threads, slice(core), isa_}, p, d);
              },
              threads_here);
        }
        break;
      }
      case kernels::OpKind::conv2d_maxpool: {
        const auto& p = std::get<kernels::Conv2dMaxpoolParams>(node.params);
        FastNode& fast = fast_[ni];
        if (fast.packed) {
          kernels::Conv2dData d;
          d.in = in, d.out = fast.acc_map.data();
          team.fork_independent(
              [&](int core) {
                host::host_conv2d({core, threads, slice(core), isa_}, *fast.packed, d);
              },
              threads_here);
          team.fork_independent(
              [&](int core) {
                kernels::conv2d_maxpool_from_acc_ho({core, threads, {}, isa_}, p,
                                                    fast.acc_map.data(), rq, out);
              },
              threads_here);
        } else {
          const kernels::Conv2dMaxpoolData d{in, weights, rq, out};
          team.fork_independent(
              [&](int core) {
                kernels::conv2d_maxpool_co({core, threads, slice(core), isa_}, p, d);
              },
              threads_here);
        }
        break;
      }
      case kernels::OpKind::maxpool: {
        const auto& p = std::get<kernels::Pool2dParams>(node.params);
        team.fork_independent(
            [&](int core) {
              kernels::maxpool_ho({core, threads, {}, isa_}, p, in, out);
            },
            threads_here);
        break;
      }
      case kernels::OpKind::avgpool: {
        const auto& p = std::get<kernels::Pool2dParams>(node.params);
        team.fork_independent(
            [&](int core) {
              kernels::avgpool_ho({core, threads, {}, isa_}, p, rq, in, out);
            },
            threads_here);
        break;
      }
      case kernels::OpKind::add: {
        const auto& p = std::get<kernels::AddParams>(node.params);
        const void* in2 = tensor(node.inputs[1]);
        team.fork_independent(
            [&](int core) {
              kernels::add_howo({core, threads, {}, isa_}, p, in, in2, out);
            },
            threads_here);
        break;
      }
      case kernels::OpKind::linear: {
        const auto& p = std::get<kernels::LinearParams>(node.params);
        kernels::LinearData d;
        d.in = in, d.weights = weights, d.rq = rq, d.out = out;
        d.bias = seg.bias_bytes > 0 ? reinterpret_cast<const int32_t*>(seg_base + seg.bias_offset)
                                    : nullptr;
        team.fork_independent(
            [&](int core) {
              kernels::linear_co({core, threads, {}, isa_}, p, d);
            },
            threads_here);
        break;
      }
    }
    LayerCounters& counters = result_.counters[ni];
    counters.kernel_calls = team.fork_count() - forks_before;
    if (const auto* c = std::get_if<kernels::Conv2dParams>(&node.params)) {
      counters.macs = static_cast<uint64_t>(c->macs());
    } else if (const auto* f = std::get_if<kernels::Conv2dMaxpoolParams>(&node.params)) {
      counters.macs = static_cast<uint64_t>(f->macs());
    } else if (const auto* l = std::get_if<kernels::LinearParams>(&node.params)) {
      counters.macs =
          static_cast<uint64_t>(l->in_features) * static_cast<uint64_t>(l->out_features);
    }
    collect(ni);
  }
}

}  // namespace wren::runtime
