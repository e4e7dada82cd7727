// `wren report --measured`'s reader and table without running anything: a
// GVSoC measurement file (the kept format), a QEMU run, and bad files.
#include "measured_run.h"

#include <gtest/gtest.h>

#include "wren/base/error.h"

namespace wren::cli {
namespace {

constexpr const char* kGvsoc =
    "# wren measurement: GVSoC\n"
    "# gap_sdk commit: a23026507efe57410b98c5945544cff3150eb996\n"
    "# mode: per-layer\n"
    "note: each layer ran alone\n"
    "layer 0 Conv_0 cycles 1000\n"
    "dump 0 Conv_0 4 fnv1a64 0123456789abcdef\n"
    "layer 1 Add_1 cycles 300\n"
    "clock: GVSoC GAP8 cluster cycles: cluster core 0's cycle counter\n"
    "total cycles 1300\n";

backend::Report two_layers() {
  backend::Report r;
  r.layers.resize(2);
  r.layers[0].name = "Conv_0", r.layers[0].macs = 4000, r.layers[0].cycles = 1100;
  r.layers[1].name = "Add_1", r.layers[1].cycles = 240;
  return r;
}

ErrorCode code_of(const std::string& text) {
  try {
    parse_measured_run(text, "m.txt");
  } catch (const Error& e) {
    return e.code();
  }
  return ErrorCode::internal;
}

TEST(MeasuredRun, ReadsAGvsocMeasurementWithItsContext) {
  const MeasuredRun run = parse_measured_run(kGvsoc, "m.txt");
  ASSERT_EQ(run.layers.size(), 2u);
  EXPECT_EQ(run.layers[1].name, "Add_1");
  EXPECT_EQ(run.layers[1].count, 300u);
  EXPECT_EQ(classify_clock(run.clock), MeasuredClock::gvsoc_cluster_cycles);
  ASSERT_EQ(run.context.size(), 3u);
  EXPECT_EQ(run.context[1].first, "gap_sdk commit");
  EXPECT_EQ(run.context[1].second, "a23026507efe57410b98c5945544cff3150eb996");
}

TEST(MeasuredRun, LayersAloneAreComparedWithoutTheirL3Stall) {
  backend::Report r = two_layers();
  r.layers[0].l3_cycles = 100;   // before the network: all of it a stall
  r.layers[1].l3_cycles = 1250;  // overlaps layer 0's own 1000 cycles: 250 stall
  r.layers[1].cycles = 490;
  const std::vector<uint64_t> alone = model_cycles_alone(r);
  ASSERT_EQ(alone.size(), 2u);
  EXPECT_EQ(alone[0], 1000u);
  EXPECT_EQ(alone[1], 240u);
  const std::string t = format_measured_table(r, parse_measured_run(kGvsoc, "m.txt"), "m.txt");
  EXPECT_NE(t.find("without the stall"), std::string::npos) << t;
  EXPECT_NE(t.find("error -4.6%"), std::string::npos) << t;  // (1240 - 1300) / 1300
}

TEST(MeasuredRun, AWholeNetworkRunChargesTheNextLayersStallToTheLayerWaitingForIt) {
  backend::Report r = two_layers();
  r.layers[1].l3_cycles = 1350;  // staged during layer 0 (1100 own): 250 stall
  r.layers[1].cycles = 490;      // 240 own + 250 stall
  const std::vector<uint64_t> whole = model_cycles_waiting_next(r);
  ASSERT_EQ(whole.size(), 2u);
  EXPECT_EQ(whole[0], 1350u);
  EXPECT_EQ(whole[1], 240u);
  const std::string run =
      "# mode: whole network, L3 staging from the HyperRAM\n"
      "layer 0 Conv_0 cycles 1300\nlayer 1 Add_1 cycles 200\n"
      "clock: GVSoC GAP8 cluster cycles: cluster core 0's cycle counter\n";
  const std::string t = format_measured_table(r, parse_measured_run(run, "w.txt"), "w.txt");
  EXPECT_NE(t.find("plus the stall on the next layer's L3 staging"), std::string::npos) << t;
  EXPECT_NE(t.find("+3.8%"), std::string::npos) << t;        // (1350 - 1300) / 1300
  EXPECT_NE(t.find("+20.0%"), std::string::npos) << t;       // (240 - 200) / 200
  EXPECT_NE(t.find("error +6.0%"), std::string::npos) << t;  // (1590 - 1500) / 1500
}

TEST(MeasuredRun, GvsocTableHasTheModelErrorPerLayerAndInTotal) {
  const std::string t =
      format_measured_table(two_layers(), parse_measured_run(kGvsoc, "m.txt"), "m.txt");
  EXPECT_NE(t.find("GVSoC GAP8 cluster cycles"), std::string::npos) << t;
  EXPECT_NE(t.find("+10.0%"), std::string::npos) << t;       // (1100 - 1000) / 1000
  EXPECT_NE(t.find("-20.0%"), std::string::npos) << t;       // (240 - 300) / 300
  EXPECT_NE(t.find("error +3.1%"), std::string::npos) << t;  // (1340 - 1300) / 1300
  EXPECT_EQ(t.find("NOT GAP8"), std::string::npos) << t;
}

TEST(MeasuredRun, QemuCountsKeepTheirWarningAndNoError) {
  const std::string run =
      "layer 0 Conv_0 cycles 9000\nlayer 1 Add_1 cycles 70\nclock: minstret under qemu\n";
  const std::string t = format_measured_table(two_layers(), parse_measured_run(run, "r"), "r");
  EXPECT_NE(t.find("NOT GAP8 cycles"), std::string::npos) << t;
  EXPECT_EQ(t.find('%'), std::string::npos) << t;
}

TEST(MeasuredRun, ATotalThatIsNotTheSumIsBadData) {
  EXPECT_EQ(code_of("layer 0 A cycles 5\nlayer 1 B cycles 6\ntotal cycles 12\n"),
            ErrorCode::invalid_data);
  EXPECT_EQ(code_of("layer 0 A cycles 5\ntotal cycles 5 x\n"), ErrorCode::invalid_data);
  EXPECT_EQ(code_of("layer 0 A cycles 5\nlayer 1 B cycles 6\ntotal cycles 11\n"),
            ErrorCode::internal);  // accepted
}

TEST(MeasuredRun, ANotMeasuredLayerIsShownAndLeftOutOfTheTotals) {
  const MeasuredRun run = parse_measured_run(
      "layer 0 Conv_0 not-measured: does not fit\nlayer 1 Add_1 cycles 300\n"
      "clock: GVSoC GAP8 cluster cycles\ntotal cycles 300\n",
      "m.txt");
  ASSERT_EQ(run.layers.size(), 2u);
  EXPECT_FALSE(run.layers[0].measured);
  const std::string t = format_measured_table(two_layers(), run, "m.txt");
  EXPECT_NE(t.find("not measured"), std::string::npos) << t;
  EXPECT_NE(t.find("over the 1 measured layers"), std::string::npos) << t;
  EXPECT_NE(t.find("model 240 cycles, measured 300"), std::string::npos) << t;
}

TEST(MeasuredRun, MissingOrOutOfOrderLayersAreBadData) {
  EXPECT_EQ(code_of("# only context\n"), ErrorCode::invalid_data);
  EXPECT_EQ(code_of("layer 1 A cycles 5\n"), ErrorCode::invalid_data);
  EXPECT_EQ(code_of("layer 0 A cycle 5\n"), ErrorCode::invalid_data);
}

TEST(MeasuredRun, LayersThatAreNotThePlansAreBadData) {
  const MeasuredRun run = parse_measured_run("layer 0 Conv_0 cycles 1\nlayer 1 X cycles 1\n", "r");
  EXPECT_THROW(format_measured_table(two_layers(), run, "r"), Error);
  const MeasuredRun one = parse_measured_run("layer 0 Conv_0 cycles 1\n", "r");
  EXPECT_THROW(format_measured_table(two_layers(), one, "r"), Error);
}

}  // namespace
}  // namespace wren::cli
