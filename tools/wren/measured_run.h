// `wren report --measured FILE`: the per-layer lines an emitted application
// printed (`layer <i> <name> cycles <n>`, `clock: <what n counts>`, an
// optional `total cycles <n>`, see emitter/README.md) next to the plan's
// cycle estimate. A kept measurement (models/targets/measured/) is the same
// lines after `# key: value` lines saying where it came from.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "wren/backend/report.h"

namespace wren::cli {

struct MeasuredLayer {
  std::string name;
  uint64_t count = 0;
  bool measured = true;  // false: `layer <i> <name> not-measured: <why>`
};

// What the clock line says was counted: it decides the table's labels.
enum class MeasuredClock { unknown, qemu_instructions, gvsoc_cluster_cycles };

struct MeasuredRun {
  std::vector<MeasuredLayer> layers;                         // by layer index
  std::string clock;                                         // the clock line's text
  std::vector<std::pair<std::string, std::string>> context;  // the `# key: value` lines
};

MeasuredClock classify_clock(const std::string& clock);

// Parses a run's text; `source` names it in errors. Error(invalid_data)
// naming the source and line when a layer line is malformed, out of order
// or absent, or when a total line disagrees with the layers' sum.
MeasuredRun parse_measured_run(const std::string& text, const std::string& source);

// Error(io) when unreadable; else parse_measured_run.
MeasuredRun read_measured_run(const std::filesystem::path& file);

// Each layer's model cycles without the stall on its own L3 prefetch: what
// a run of that layer alone, its weights already in L2, is compared with.
std::vector<uint64_t> model_cycles_alone(const backend::Report& report);

// Each layer's model cycles as a whole-network run of wren emit's engine
// counts them: its own time plus the stall on the next layer's L3 staging,
// which it issues and waits for (the model charges that stall to the next
// layer); layer 0's own staging happens before the first layer.
std::vector<uint64_t> model_cycles_waiting_next(const backend::Report& report);

// One row per layer: the model's cycles and MACs beside the measured count
// (and, for GVSoC cycles, the model's error); Error(invalid_data) when the
// run's layers are not the plan's.
std::string format_measured_table(const backend::Report& report, const MeasuredRun& run,
                                  const std::string& source);

}  // namespace wren::cli
