#include "wren/replay/summary.h"

#include <fmt/format.h>

namespace wren::replay {

ReplaySummary summarise(const std::vector<FrameRecord>& records,
                        const perception::PerceptionParams& params,
                        const std::vector<perception::PerceptionMode>& modes) {
  ReplaySummary s;
  s.frames = records.size();
  for (perception::PerceptionMode m : modes) s.modes.push_back({.mode = m});
  for (std::size_t a = 0; a < modes.size(); ++a) {
    for (std::size_t b = a + 1; b < modes.size(); ++b)
      s.disagreements.push_back({.a = modes[a], .b = modes[b]});
  }
  for (const FrameRecord& r : records) {
    std::vector<Decision> d;
    for (std::size_t i = 0; i < modes.size(); ++i) {
      const perception::PerceptionOutput& o = r.modes[i];
      d.push_back(decide(o, params));
      ModeShares& m = s.modes[i];
      (d.back() == Decision::left    ? m.left
       : d.back() == Decision::right ? m.right
                                     : m.straight) += 1;
      m.stop += is_stop(o) ? 1 : 0;
      m.vetoed += o.agreement == 0 ? 1 : 0;
    }
    std::size_t k = 0;
    for (std::size_t a = 0; a < modes.size(); ++a) {
      for (std::size_t b = a + 1; b < modes.size(); ++b, ++k) {
        s.disagreements[k].decision += d[a] != d[b] ? 1 : 0;
        s.disagreements[k].stop += is_stop(r.modes[a]) != is_stop(r.modes[b]) ? 1 : 0;
      }
    }
  }
  return s;
}

std::string format_summary(const ReplaySummary& s) {
  const double n = s.frames > 0 ? static_cast<double>(s.frames) : 1.0;
  auto pct = [n](std::size_t c) {
    return fmt::format("{:5.1f}%", 100.0 * static_cast<double>(c) / n);
  };
  std::string out = fmt::format("{}: {} camera frames in {:.2f} s ({:.1f} frames/s)\n", s.flight,
                                s.frames, s.seconds, s.frames_per_second());
  out += fmt::format("  {:<8} {:>7} {:>9} {:>7} {:>7} {:>9}\n", "mode", "left", "straight", "right",
                     "stop", "1_a = 0");
  for (const ModeShares& m : s.modes) {
    out += fmt::format("  {:<8} {:>7} {:>9} {:>7} {:>7} {:>9}\n", perception::mode_name(m.mode),
                       pct(m.left), pct(m.straight), pct(m.right), pct(m.stop), pct(m.vetoed));
  }
  for (const ModeDisagreement& d : s.disagreements) {
    out += fmt::format("  {} vs {}: turn differs on {} frames ({}), stop differs on {} ({})\n",
                       perception::mode_name(d.a), perception::mode_name(d.b), d.decision,
                       pct(d.decision), d.stop, pct(d.stop));
  }
  return out;
}

}  // namespace wren::replay
