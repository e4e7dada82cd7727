#include "measured_run.h"

#include <fmt/core.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "wren/base/error.h"

namespace wren::cli {
namespace {

struct ClockLabel {
  MeasuredClock clock;
  const char* marker;  // a word of the clock line
  const char* note;
};

constexpr ClockLabel kClockLabels[] = {
    {MeasuredClock::qemu_instructions, "minstret",
     "note: QEMU instruction counts of the portable rv32imc build (all 8 harts together, plain "
     "C, no Xpulp), NOT GAP8 cycles; compare per-layer shapes and overheads, not totals"},
    {MeasuredClock::gvsoc_cluster_cycles, "GVSoC",
     "note: GVSoC GAP8 cluster cycles (cluster core 0's cycle counter from a layer's start to "
     "the end of its last transfer; simulated gap_rev1, not silicon); error = (model - "
     "measured) / measured; model l3: the model's L3 -> L2 staging time, which a layer run "
     "alone does not include"},
};

const ClockLabel* label_of(const std::string& clock) {
  for (const ClockLabel& l : kClockLabels)
    if (clock.find(l.marker) != std::string::npos) return &l;
  return nullptr;
}

bool starts_with(const std::string& line, const char* prefix) {
  return line.rfind(prefix, 0) == 0;
}

void parse_context(const std::string& line, MeasuredRun& run) {
  const std::size_t colon = line.find(':');
  if (colon == std::string::npos) return;  // a plain comment
  const std::size_t begin = line.find_first_not_of(" #");
  const std::size_t value = line.find_first_not_of(' ', colon + 1);
  if (begin == std::string::npos || begin >= colon) return;
  run.context.emplace_back(line.substr(begin, colon - begin),
                           value == std::string::npos ? "" : line.substr(value));
}

std::string percent(double model, double measured) {
  return measured > 0 ? fmt::format("{:+.1f}%", 100.0 * (model - measured) / measured) : "-";
}

// A run of every layer alone on an L2 holding its weights (`# mode: per
// layer...`) has no L3 staging to wait for.
bool layers_alone(const MeasuredRun& run) {
  for (const auto& [key, value] : run.context) {
    if (key == "mode" && (starts_with(value, "per layer") || starts_with(value, "per-layer")))
      return true;
  }
  return false;
}

// A whole-network run with real L3 staging (`# mode: whole network...`).
bool whole_network(const MeasuredRun& run) {
  for (const auto& [key, value] : run.context)
    if (key == "mode" && starts_with(value, "whole network")) return true;
  return false;
}

}  // namespace

std::vector<uint64_t> model_cycles_alone(const backend::Report& report) {
  // As the plan builder splits them: a layer's total is its own time plus
  // the stall on its L3 prefetch, which overlaps the previous layer's own time.
  std::vector<uint64_t> alone;
  uint64_t previous = 0;
  for (const backend::LayerReport& l : report.layers) {
    const uint64_t stall = l.l3_cycles > previous ? l.l3_cycles - previous : 0;
    previous = l.cycles > stall ? l.cycles - stall : 0;
    alone.push_back(previous);
  }
  return alone;
}

std::vector<uint64_t> model_cycles_waiting_next(const backend::Report& report) {
  const std::vector<uint64_t> alone = model_cycles_alone(report);
  std::vector<uint64_t> own = alone;
  for (std::size_t i = 0; i + 1 < own.size(); ++i)
    own[i] += report.layers[i + 1].cycles - alone[i + 1];
  return own;
}

MeasuredClock classify_clock(const std::string& clock) {
  const ClockLabel* l = label_of(clock);
  return l ? l->clock : MeasuredClock::unknown;
}

MeasuredRun parse_measured_run(const std::string& text, const std::string& source) {
  MeasuredRun run;
  std::istringstream in(text);
  std::string line;
  bool has_total = false;
  uint64_t total = 0;
  int total_line = 0;
  for (int number = 1; std::getline(in, line); ++number) {
    if (starts_with(line, "#")) parse_context(line, run);
    if (starts_with(line, "clock: ")) run.clock = line.substr(7);
    if (starts_with(line, "total cycles ")) {
      std::istringstream words(line.substr(13));
      std::string rest;
      if (!(words >> total) || (words >> rest)) {
        fail(ErrorCode::invalid_data, "{}:{}: expected 'total cycles <count>', got '{}'", source,
             number, line);
      }
      has_total = true, total_line = number;
    }
    if (!starts_with(line, "layer ")) continue;
    std::istringstream words(line.substr(6));
    std::size_t index = 0;
    std::string word;
    MeasuredLayer layer;
    const bool read = bool(words >> index >> layer.name >> word);
    layer.measured = word != "not-measured:";
    if (!read || (layer.measured && (word != "cycles" || !(words >> layer.count))) ||
        index != run.layers.size()) {
      fail(ErrorCode::invalid_data,
           "{}:{}: expected 'layer {} <name> cycles <count>' (wren emit's application), got '{}'",
           source, number, run.layers.size(), line);
    }
    run.layers.push_back(layer);
  }
  if (run.layers.empty())
    fail(ErrorCode::invalid_data, "{}: no 'layer <i> <name> cycles <n>' line", source);
  uint64_t sum = 0;
  for (const MeasuredLayer& l : run.layers) sum += l.count;
  if (has_total && total != sum) {
    fail(ErrorCode::invalid_data, "{}:{}: total cycles {} is not the layers' sum {}", source,
         total_line, total, sum);
  }
  return run;
}

MeasuredRun read_measured_run(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(ErrorCode::io, "{}: cannot open the measured run", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_measured_run(text.str(), file.string());
}

std::string format_measured_table(const backend::Report& report, const MeasuredRun& run,
                                  const std::string& source) {
  if (run.layers.size() != report.layers.size()) {
    fail(ErrorCode::invalid_data, "{}: {} layers measured, the plan has {}", source,
         run.layers.size(), report.layers.size());
  }
  const ClockLabel* label = label_of(run.clock);
  const bool with_error = label && label->clock == MeasuredClock::gvsoc_cluster_cycles;
  std::string out =
      fmt::format("measured: {} ({})\n", source, run.clock.empty() ? "no clock line" : run.clock);
  for (const auto& [key, value] : run.context) out += fmt::format("  {}: {}\n", key, value);
  out += fmt::format("{}\n", label ? label->note
                                   : "note: the measured counter is the build's own (see the "
                                     "clock line)");
  const bool alone = layers_alone(run), whole = !alone && whole_network(run);
  if (alone)
    out += "model cyc: each layer alone, without the stall on its L3 staging (as measured)\n";
  if (whole)
    out +=
        "model cyc: each layer's own time plus the stall on the next layer's L3 staging, "
        "which it waits for (as measured: the L3 time is in the run)\n";
  out += fmt::format("{:<3} {:<16} {:>10} {:>12} {:>12} {:>14} {:>9} {:>10}", "#", "layer", "MACs",
                     "model cyc", "model comp", "measured", "per MAC", "meas/model");
  out += with_error ? fmt::format(" {:>8} {:>10} {:>7}\n", "error", "model l3", "bound") : "\n";
  const std::vector<uint64_t> alone_cycles = model_cycles_alone(report);
  const std::vector<uint64_t> whole_cycles = model_cycles_waiting_next(report);
  uint64_t model = 0, measured = 0, macs = 0;
  for (std::size_t i = 0; i < run.layers.size(); ++i) {
    backend::LayerReport l = report.layers[i];
    if (alone) l.cycles = alone_cycles[i];
    if (whole) l.cycles = whole_cycles[i];
    const MeasuredLayer& m = run.layers[i];
    if (m.name != l.name) {
      fail(ErrorCode::invalid_data, "{}: layer {} is '{}', the plan's is '{}'", source, i, m.name,
           l.name);
    }
    if (!m.measured) {
      out += fmt::format("{:<3} {:<16} {:>10} {:>12} {:>12} {:>14}\n", i, l.name, l.macs, l.cycles,
                         l.compute_cycles, "not measured");
      continue;
    }
    const std::string per_mac =
        l.macs ? fmt::format("{:.2f}", double(m.count) / double(l.macs)) : "-";
    const std::string ratio =
        l.cycles ? fmt::format("{:.2f}", double(m.count) / double(l.cycles)) : "-";
    out += fmt::format("{:<3} {:<16} {:>10} {:>12} {:>12} {:>14} {:>9} {:>10}", i, l.name, l.macs,
                       l.cycles, l.compute_cycles, m.count, per_mac, ratio);
    out += with_error
               ? fmt::format(" {:>8} {:>10} {:>7}\n", percent(double(l.cycles), double(m.count)),
                             l.l3_cycles, l.bound)
               : "\n";
    model += l.cycles, measured += m.count, macs += l.macs;
  }
  const std::size_t missing = static_cast<std::size_t>(std::count_if(
      run.layers.begin(), run.layers.end(), [](const MeasuredLayer& m) { return !m.measured; }));
  if (missing)
    out += fmt::format("total over the {} measured layers:\n", run.layers.size() - missing);
  out += fmt::format("total: model {} cycles, measured {} ({:.2f} per MAC, {:.2f} x the model)",
                     model, measured, macs ? double(measured) / double(macs) : 0.0,
                     model ? double(measured) / double(model) : 0.0);
  out += with_error ? fmt::format(", error {}\n", percent(double(model), double(measured))) : "\n";
  return out;
}

}  // namespace wren::cli
