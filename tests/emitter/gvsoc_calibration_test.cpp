// The cost table of wren's own emitted kernels on GAP8
// (models/targets/gap8-wren-c.toml) against the GVSoC measurements kept in
// models/targets/measured/ (GVSoC itself is not needed): every row of
// models/targets/gap8_wren_c_calibration.md is what `wren compile --target
// gap8-wren-c.toml` and `wren report --measured` give now, and every layer
// above 1 % of its plan's measured total is within ±15 % of its measurement.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "emit_support.h"

namespace wren::emit_test {
namespace {

struct MeasuredPlan {
  const char* set;       // fit: the coefficients were fitted on it; check: they were not
  const char* label;     // the table's plan column
  const char* manifest;  // models/*.toml
  const char* tiler;     // wren compile --tiler
  const char* measured;  // models/targets/measured/*.txt
  // A layer the model is known to miss, shown but not bounded (the table
  // says why); "" when none.
  const char* gap_layer;
  // Layers of a check plan a coefficient was fitted on (fit rows), each
  // between spaces.
  const char* fit_layers;
  // More wren compile options: --saturate-residuals for plans measured
  // before NEMO's unclipped sums were kept as channel copies (DORY's 8-bit
  // deployment, byte-identical to those plans).
  const char* compile_args;
};

constexpr MeasuredPlan kPlans[] = {
    {"fit", "nemo-dronet, DORY tiler", "models/nemo-dronet.toml", "dory",
     "models/targets/measured/nemo-dronet-dory-tiler-gvsoc.txt", "", "", "--saturate-residuals"},
    {"check", "quantlab-dronet-v3, DORY tiler", "models/quantlab-dronet-v3.toml", "dory",
     "models/targets/measured/quantlab-dronet-v3-dory-tiler-gvsoc.txt", "", "", ""},
    {"check", "nemo-dronet saturating, wren tiler", "models/nemo-dronet.toml", "wren",
     "models/targets/measured/nemo-dronet-saturating-wren-c-gvsoc.txt", "", " MaxPool_12 Add_53 ",
     "--saturate-residuals"},
    {"check", "quantlab-dronet-v3, wren tiler", "models/quantlab-dronet-v3.toml", "wren",
     "models/targets/measured/quantlab-dronet-v3-wren-c-gvsoc.txt", "", "", ""},
    {"check", "nemo-dronet, wren tiler", "models/nemo-dronet.toml", "wren",
     "models/targets/measured/nemo-dronet-wren-c-gvsoc.txt", "", " MaxPool_12 Add_53 ", ""},
};

struct LayerRow {
  int index = 0;
  std::string name;
  unsigned long long model = 0, measured = 0;
};

// The layer rows of `wren report --measured`'s table:
// "<i> <name> <MACs> <model cyc> <model comp> <measured> ...".
std::vector<LayerRow> layer_rows(const std::string& report) {
  std::vector<LayerRow> rows;
  std::istringstream in(report);
  std::string line;
  while (std::getline(in, line)) {
    LayerRow r;
    char name[128];
    unsigned long long macs = 0, comp = 0;
    if (std::sscanf(line.c_str(), "%d %127s %llu %llu %llu %llu", &r.index, name, &macs, &r.model,
                    &comp, &r.measured) != 6)
      continue;
    r.name = name;
    rows.push_back(r);
  }
  return rows;
}

std::vector<std::string> table_rows(const fs::path& table) {
  std::vector<std::string> rows;
  std::istringstream in(read_text(table));
  std::string line;
  while (std::getline(in, line)) {
    for (const char* set : {"| fit |", "| check |", "| gap |"}) {
      if (line.rfind(set, 0) == 0) rows.push_back(line);
    }
  }
  return rows;
}

TEST(GvsocCalibration, WrenCCostTableMatchesEveryMeasuredLayer) {
  const char* repo = std::getenv("WREN_SOURCE_DIR");
  ASSERT_NE(repo, nullptr) << "WREN_SOURCE_DIR (set by ctest) names the repository";
  const fs::path root(repo);
  const std::vector<std::string> table =
      table_rows(root / "models/targets/gap8_wren_c_calibration.md");
  const fs::path dir = work_dir() / "gvsoc_calibration";
  fs::create_directories(dir);
  std::size_t row = 0;
  for (const MeasuredPlan& p : kPlans) {
    const fs::path plan = dir / "plan.wplan";
    ASSERT_EQ(
        run_command(fmt::format("cd {} && {} compile --manifest {} --tiler {} --target {} "
                                "{} -o {} -q",
                                quote(root), wren_cli(), p.manifest, p.tiler,
                                "models/targets/gap8-wren-c.toml", p.compile_args, quote(plan)))
            .exit_code,
        0)
        << p.label;
    const CommandResult r = run_command(fmt::format("{} report {} --measured {}", wren_cli(),
                                                    quote(plan), quote(root / p.measured)));
    ASSERT_EQ(r.exit_code, 0) << p.label << "\n" << r.out;
    const std::vector<LayerRow> layers = layer_rows(r.out);
    ASSERT_FALSE(layers.empty()) << r.out;
    unsigned long long total = 0;
    for (const LayerRow& l : layers) total += l.measured;
    for (const LayerRow& l : layers) {
      const double share = static_cast<double>(l.measured) / static_cast<double>(total);
      const double error = (static_cast<double>(l.model) - static_cast<double>(l.measured)) /
                           static_cast<double>(l.measured);
      const bool gap = l.name == p.gap_layer;
      const bool fit = std::string(p.fit_layers).find(" " + l.name + " ") != std::string::npos;
      const char* set = gap ? "gap" : (fit ? "fit" : p.set);
      const std::string expected =
          fmt::format("| {} | {} | {} | {} | {:.1f}% | {} | {} | {:+.1f}% |", set, p.label, l.index,
                      l.name, share * 100, l.measured, l.model, error * 100);
      ASSERT_LT(row, table.size()) << "the table lacks: " << expected;
      EXPECT_EQ(table[row], expected) << "row " << row;
      if (share > 0.01 && !gap) {
        EXPECT_LE(std::abs(error), 0.15) << p.label << " " << l.name << ": within ±15 %";
      }
      ++row;
    }
  }
  EXPECT_EQ(row, table.size()) << "the table has rows no measured layer gives";
}

}  // namespace
}  // namespace wren::emit_test
