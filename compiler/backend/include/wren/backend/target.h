// The hardware a plan is compiled for, read from a TOML target description
// (models/targets/gap8.toml). Nothing about GAP8 is hard-coded in C++: sizes,
// budgets, frequencies, DMA costs and the cycle model's kernel coefficients
// all come from the file, which is validated on load (every key present,
// positive, consistent), errors naming the file and the key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace wren::backend {

// Cost of the DMA engine of one memory boundary, in cluster cycles.
struct DmaCost {
  double bytes_per_cycle = 0;  // sustained bandwidth
  double setup_cycles = 0;     // per transfer (programming, completion wait)
  double row_cycles = 0;       // per 1-D row of a 2-D/3-D transfer
  // Cluster core 0 programming one engine command (transfer_commands()),
  // between the forks: serial with the compute, not overlapped.
  double command_cycles = 0;
};

// Coefficients of the kernel cost model (docs/cycle-model.md), in cluster
// cycles of one core unless named otherwise. The loops are PULP-NN's on
// RI5CY + Xpulp; gap8.toml says what each number was fitted to.
struct KernelCost {
  // Matrix product, 4 output channels x 2 pixels: one step is 4 input bytes
  // (6 loads + 8 sdotp); a leftover byte of K is 8 scalar MACs.
  double block_step_cycles = 0;
  double block_overhead_cycles = 0;         // pointers, bias, loop per block
  double leftover_channel_step_cycles = 0;  // 1 channel x 2 pixels, per 4 bytes
  double leftover_channel_overhead_cycles = 0;
  double leftover_pixel_step_cycles = 0;  // the odd pixel: 1 channel x 1 pixel, per 4 bytes
  double leftover_pixel_overhead_cycles = 0;
  double k_tail_cycles_per_mac = 0;  // scalar MACs when K % 4 != 0
  // Requantization of one output (BN/ReLU: k * acc + lambda, shift, clip)
  // with 32- or 64-bit parameters.
  double requant32_cycles = 0;
  double requant64_cycles = 0;
  // im2col gather: per output pixel, per copy call (one per kernel row
  // inside the image, one per kernel element at a border), per 4-byte word
  // and per leftover byte of a copy.
  double im2col_pixel_cycles = 0;
  double conv1d_pixel_cycles = 0;  // DORY's 1-D kernels (conv1d_im2col_wo)
  double im2col_copy_cycles = 0;
  double im2col_word_cycles = 0;
  double im2col_byte_cycles = 0;
  double pointwise_pixel_cycles = 0;  // per pixel set-up without im2col
  double psum_cycles_per_output = 0;  // reading acc_in
  // Depthwise (PULP-NN's CHW kernel): the HWC -> CHW rearrangement of the
  // tile input (byte-wise 2-D DMA, one per channel, serialised), the column
  // buffer fill per 4-byte word, the dot product per 4 MACs, per output.
  double depthwise_transpose_cycles_per_byte = 0;
  double depthwise_channel_cycles = 0;
  double depthwise_column_word_cycles = 0;
  double depthwise_step_cycles = 0;
  double depthwise_output_cycles = 0;
  double depthwise_output_store_cycles = 0;  // per output byte, written back pixel-wise
  double pool_cycles_per_window_element = 0;
  double pool_output_cycles = 0;
  double pool_pixel_cycles = 0;             // max pool: per output pixel (window clip, call)
  double pool_leftover_channel_cycles = 0;  // max pool: more per channel of C % 4 (no 4-lane max)
  double avgpool_cycles_per_window_element = 0;  // byte-wise sums (no SIMD max)
  double avgpool_output_cycles = 0;
  double add_cycles_per_element = 0;
  double add_copy_cycles_per_element =
      0;                          // each output copy beyond the first (clip, subtract, store)
  double linear_step_cycles = 0;  // 4 MACs of one output
  double linear_output_cycles = 0;
  double fork_cycles = 0;     // team fork per kernel call
  double barrier_cycles = 0;  // barriers and bookkeeping of one tile
  double layer_cycles = 0;    // per layer: prologue, parameter copies, waits
};

struct Target {
  std::string name;
  std::string source;     // file it was read from (for messages)
  std::string toml_text;  // the description as read, stored in the plan

  int cores = 0;
  double cluster_hz = 0;
  double fc_hz = 0;

  uint32_t l1_bytes = 0;
  uint32_t l1_stack_core0_bytes = 0;
  uint32_t l1_stack_other_bytes = 0;
  uint32_t l1_budget_bytes = 0;  // what tiles may use
  uint32_t l1_alignment_bytes = 0;

  uint32_t l2_bytes = 0;
  uint32_t l2_reserved_bytes = 0;  // code, runtime, FC stacks
  uint32_t l2_alignment_bytes = 0;
  uint32_t l3_bytes = 0;

  DmaCost l2_l1;  // cluster DMA, both directions
  DmaCost l3_l2;  // micro-DMA HyperRAM -> L2, in cycles of cluster_hz (derived)
  // HyperRAM in absolute units (its bus clock does not follow the cluster).
  double l3_bytes_per_second = 0;
  double l3_setup_seconds = 0;
  double l3_row_seconds = 0;

  // What the cycle model's coefficients were calibrated on (a table of
  // measured vs predicted), named next to every cycle figure.
  std::string calibration;

  KernelCost cost;

  uint32_t l2_usable_bytes() const { return l2_bytes - l2_reserved_bytes; }
};

// Parses and validates; `source` names the text in error messages.
// Throws Error(invalid_config) naming source and key.
Target parse_target(const std::string& toml_text, const std::string& source);
// Reads the file (Error(io) when unreadable), then parse_target().
Target load_target(const std::filesystem::path& path);
// models/targets/gap8.toml of wren's own data (wren::find_own_data: next to
// an installed binary, else the source tree).
Target load_default_target();

// The `[calibration] table` of a target description; "" when the text has
// none or does not parse (plans keep the text they were compiled with).
std::string target_calibration(const std::string& toml_text);

// The same target at other clocks: the L3 costs follow (in cycles).
Target at_clocks(const Target& target, double cluster_hz, double fc_hz);

// Overrides the L1 bytes the tiler may use; Error(usage) when the budget
// exceeds the L1 size minus the stacks or is zero.
void set_l1_budget(Target& target, uint32_t budget_bytes);

}  // namespace wren::backend
