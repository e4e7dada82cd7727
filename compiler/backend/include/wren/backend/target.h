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
};

// Coefficients of the kernel cost model (docs/cycle-model.md), in cluster cycles of one core.
struct KernelCost {
  // Convolution inner loop: 4 output channels x 2 pixels, one step = 4 input
  // bytes (two sdotp per accumulator pair).
  double block_step_cycles = 0;
  double block_epilogue_cycles = 0;         // requantize + store 8 outputs, block setup
  double leftover_channel_step_cycles = 0;  // 1 channel x 2 pixels
  double leftover_channel_epilogue_cycles = 0;
  double leftover_pixel_step_cycles = 0;  // 4 channels x 1 pixel
  double leftover_pixel_epilogue_cycles = 0;
  double k_tail_cycles_per_mac = 0;  // scalar MACs when K % 4 != 0
  double im2col_cycles_per_byte = 0;
  double im2col_pixel_cycles = 0;     // per pixel column set-up
  double pointwise_pixel_cycles = 0;  // per pixel set-up without im2col
  double psum_cycles_per_output = 0;  // reading acc_in
  double depthwise_cycles_per_mac = 0;
  double depthwise_output_cycles = 0;
  double pool_cycles_per_window_element = 0;
  double pool_output_cycles = 0;
  double add_cycles_per_element = 0;
  double linear_step_cycles = 0;  // 4 MACs of one output
  double linear_output_cycles = 0;
  double fork_cycles = 0;     // team fork per kernel call
  double barrier_cycles = 0;  // barrier at the end of a kernel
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
  DmaCost l3_l2;  // micro-DMA HyperRAM -> L2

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

// Overrides the L1 bytes the tiler may use; Error(usage) when the budget
// exceeds the L1 size minus the stacks or is zero.
void set_l1_budget(Target& target, uint32_t budget_bytes);

}  // namespace wren::backend
