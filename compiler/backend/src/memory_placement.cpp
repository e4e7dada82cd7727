#include "wren/backend/memory_placement.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "wren/backend/l3_bands.h"
#include "wren/base/error.h"
#include "wren/kernels/types.h"

namespace wren::backend {
namespace {

uint64_t align_up(uint64_t v, uint64_t a) {
  return (v + a - 1) / a * a;
}

// What each planned L2 buffer holds, to pick what to move when L2 overflows.
struct BufferOwner {
  enum Kind : uint8_t { tensor, segment, band_staging } kind = tensor;
  int id = 0;  // tensor id, or op index
};

// Where activations go: in L2 unless a tensor was moved to L3, and the
// output rows per band of every op that reads or writes an L3 tensor.
struct ActivationHome {
  std::vector<bool> in_l3;     // tensor id
  std::vector<int> band_rows;  // op (0: not banded)
};

// The ops that write or read each tensor.
std::vector<std::vector<int>> tensor_users(const ir::Graph& g) {
  std::vector<std::vector<int>> users(g.tensors.size());
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    users[static_cast<std::size_t>(g.ops[i].output)].push_back(static_cast<int>(i));
    for (int id : g.ops[i].inputs)
      users[static_cast<std::size_t>(id)].push_back(static_cast<int>(i));
  }
  return users;
}

// A tensor may live in L3 when every op touching it can run in bands and
// has more than one output row to split.
bool movable_to_l3(const ir::Graph& g, const std::vector<int>& users) {
  if (users.empty()) return false;
  for (int i : users) {
    const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
    if (!bandable(op)) return false;
  }
  return true;
}

// Node whose live buffers sum highest (where the plan peaks).
int busiest_node(const std::vector<PlannedBuffer>& buffers, int nodes) {
  std::vector<uint64_t> live(static_cast<std::size_t>(std::max(nodes, 1)), 0);
  for (const PlannedBuffer& b : buffers)
    for (int n = std::max(0, b.first_use); n <= b.last_use && n < nodes; ++n)
      live[static_cast<std::size_t>(n)] += b.bytes;
  return static_cast<int>(std::max_element(live.begin(), live.end()) - live.begin());
}

// One step that lowers the busiest node's L2: move its largest movable L2
// tensor to L3 (its users then run in bands of half their rows), or halve
// the bands of the op whose staging is largest there. False: nothing left.
bool relieve_activations(const ir::Graph& g, const std::vector<PlannedBuffer>& buffers,
                         const std::vector<BufferOwner>& owners, ActivationHome& home) {
  const int n = static_cast<int>(g.ops.size());
  const int node = busiest_node(buffers, n);
  std::vector<std::size_t> alive;
  for (std::size_t b = 0; b < buffers.size(); ++b)
    if (buffers[b].first_use <= node && node <= buffers[b].last_use) alive.push_back(b);
  std::stable_sort(alive.begin(), alive.end(), [&](std::size_t a, std::size_t b) {
    return buffers[a].bytes > buffers[b].bytes;
  });
  const std::vector<std::vector<int>> users = tensor_users(g);
  for (std::size_t b : alive) {
    const BufferOwner& o = owners[b];
    if (o.kind == BufferOwner::tensor) {
      const std::vector<int>& u = users[static_cast<std::size_t>(o.id)];
      if (!movable_to_l3(g, u)) continue;
      home.in_l3[static_cast<std::size_t>(o.id)] = true;
      for (int i : u) {
        int& rows = home.band_rows[static_cast<std::size_t>(i)];
        const int out_h = g.tensor(g.ops[static_cast<std::size_t>(i)].output).shape.h;
        if (rows == 0) rows = std::max(1, (out_h + 1) / 2);
      }
      return true;
    }
    if (o.kind == BufferOwner::band_staging) {
      int& rows = home.band_rows[static_cast<std::size_t>(o.id)];
      if (rows <= 1) continue;
      rows = (rows + 1) / 2;
      return true;
    }
  }
  return false;
}

// L3 offsets of the L3 tensors, after `base` (the weights), lifetimes shared.
uint64_t place_l3_activations(const ir::Graph& g, const std::vector<Lifetime>& life,
                              uint64_t alignment, uint64_t base, MemoryPlacement& m) {
  MemoryPlanner planner(alignment);
  std::vector<int> buffer(g.tensors.size(), -1);
  for (std::size_t t = 0; t < g.tensors.size(); ++t) {
    if (!m.tensor_in_l3[t]) continue;
    buffer[t] = planner.add_buffer(g.tensors[t].name, tensor_bytes(g.tensors[t]), life[t].first,
                                   life[t].last);
  }
  const std::vector<PlannedBuffer> placed = planner.plan();
  m.tensor_l3_offset.assign(g.tensors.size(), 0);
  for (std::size_t t = 0; t < g.tensors.size(); ++t)
    if (buffer[t] >= 0)
      m.tensor_l3_offset[t] = base + placed[static_cast<std::size_t>(buffer[t])].offset;
  return align_up(peak_bytes(placed), alignment);
}

}  // namespace

uint64_t tensor_bytes(const ir::Tensor& t) {
  return static_cast<uint64_t>(t.shape.elements()) * kernels::dtype_bytes(t.dtype);
}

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

uint32_t MemoryPlacement::tensor_offset(int tensor) const {
  if (tensor_lives_in_l3(tensor))
    return static_cast<uint32_t>(tensor_l3_offset[static_cast<std::size_t>(tensor)]);
  const int b = tensor_buffer[static_cast<std::size_t>(tensor)];
  return b >= 0 ? static_cast<uint32_t>(l2[static_cast<std::size_t>(b)].offset) : 0;
}

MemoryPlacement place_memory(const ir::Graph& g, const Target& target, WeightHome weights) {
  std::vector<ParamLayout> layouts;
  for (const ir::Op& op : g.ops) layouts.push_back(param_layout(op));
  const int n = static_cast<int>(g.ops.size());
  const std::vector<Lifetime> life = tensor_lifetimes(g);
  const uint64_t budget = target.l2_usable_bytes();
  std::vector<bool> in_l3(static_cast<std::size_t>(n), weights == WeightHome::l3);
  ActivationHome home{std::vector<bool>(g.tensors.size(), false),
                      std::vector<int>(static_cast<std::size_t>(n), 0)};
  bool activations_moved = false;
  for (;;) {
    MemoryPlanner planner(target.l2_alignment_bytes);
    std::vector<BufferOwner> owners;
    MemoryPlacement m;
    m.tensor_buffer.assign(g.tensors.size(), -1);
    m.segment_buffer.assign(static_cast<std::size_t>(n), -1);
    uint64_t activations = 0;
    for (std::size_t t = 0; t < g.tensors.size(); ++t) {
      if (life[t].last < life[t].first || home.in_l3[t]) continue;
      m.tensor_buffer[t] = planner.add_buffer(g.tensors[t].name, tensor_bytes(g.tensors[t]),
                                              life[t].first, life[t].last);
      owners.push_back({BufferOwner::tensor, static_cast<int>(t)});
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
      owners.push_back({BufferOwner::segment, i});
    }
    if (activations_moved) {
      m.band_input.assign(static_cast<std::size_t>(n), {});
      m.band_output.assign(static_cast<std::size_t>(n), -1);
      for (int i = 0; i < n; ++i) {
        const int rows = home.band_rows[static_cast<std::size_t>(i)];
        if (rows == 0) continue;
        const ir::Op& op = g.ops[static_cast<std::size_t>(i)];
        std::vector<int>& in = m.band_input[static_cast<std::size_t>(i)];
        for (std::size_t k = 0; k < op.inputs.size(); ++k) {
          const int id = op.inputs[k];
          in.push_back(-1);
          if (!home.in_l3[static_cast<std::size_t>(id)]) continue;
          const uint64_t bytes = tensor_row_bytes(g.tensor(id)) *
                                 static_cast<uint64_t>(max_band_input_rows(g, op, rows));
          in.back() = planner.add_buffer(op.name + ".band_in" + std::to_string(k), bytes, i, i);
          owners.push_back({BufferOwner::band_staging, i});
        }
        if (home.in_l3[static_cast<std::size_t>(op.output)]) {
          const uint64_t bytes = tensor_row_bytes(g.tensor(op.output)) *
                                 static_cast<uint64_t>(std::min(rows, g.tensor(op.output).shape.h));
          m.band_output[static_cast<std::size_t>(i)] =
              planner.add_buffer(op.name + ".band_out", bytes, i, i);
          owners.push_back({BufferOwner::band_staging, i});
        }
      }
    }
    m.l2 = planner.plan();
    m.l2_peak = peak_bytes(m.l2);
    if (m.l2_peak <= budget) {
      m.in_l3 = in_l3;
      m.layouts = layouts;
      m.lifetimes = life;
      m.l3_offset.assign(static_cast<std::size_t>(n), 0);
      for (int i = 0; i < n; ++i) {
        if (!in_l3[static_cast<std::size_t>(i)]) continue;
        m.l3_offset[static_cast<std::size_t>(i)] = m.l3_bytes;
        m.l3_bytes = align_up(m.l3_bytes + layouts[static_cast<std::size_t>(i)].bytes,
                              target.l2_alignment_bytes);
      }
      const uint64_t weights_l3 = m.l3_bytes;
      if (activations_moved) {
        m.tensor_in_l3 = home.in_l3;
        m.band_rows = home.band_rows;
        m.l3_activation_bytes =
            place_l3_activations(g, life, target.l2_alignment_bytes, m.l3_bytes, m);
        m.l3_bytes += m.l3_activation_bytes;
      }
      if (m.l3_bytes > target.l3_bytes) {
        fail(ErrorCode::does_not_fit,
             "network '{}' does not fit: {} bytes of weights and {} of activations in L3 exceed "
             "its {} bytes by {}",
             g.name, weights_l3, m.l3_activation_bytes, target.l3_bytes,
             m.l3_bytes - target.l3_bytes);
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
    if (largest >= 0) {
      in_l3[static_cast<std::size_t>(largest)] = true;
      continue;
    }
    // Every weight is in L3: activations follow, the largest where L2 peaks.
    if (relieve_activations(g, m.l2, owners, home)) {
      activations_moved = true;
      continue;
    }
    fail(ErrorCode::does_not_fit,
         "network '{}' fits neither L2 nor L2+L3: with every weight in L3 and activations in L3 "
         "where their layers run in row bands, it needs {} bytes of L2 ({} of activations in L2), "
         "{} usable ({} minus {} reserved): {} bytes too many",
         g.name, m.l2_peak, activations, budget, target.l2_bytes, target.l2_reserved_bytes,
         m.l2_peak - budget);
  }
}

}  // namespace wren::backend
