// wren::replay::run_replay on the four recorded flights: one row per camera
// frame, identical rows across runs, thread counts and emulate/fast, the
// video and plot files, atomic output, and wiring checks of the CNN step
// against the untiled IR reference executor.
#include "wren/replay/replay.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "replay_test_support.h"
#include "wren/backend/compile.h"
#include "wren/backend/post_nodes.h"
#include "wren/backend/target.h"
#include "wren/formats/image.h"
#include "wren/frontend/import.h"
#include "wren/ir/reference_executor.h"
#include "wren/replay/flight.h"

namespace wren::replay_test {
namespace {

namespace p = perception;

class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    plan_dir_ = new ScratchDir("plan");
    const fs::path onnx = find_data("models/nemo-dronet/model_int.onnx");
    frontend::ImportedModel imported = frontend::import_onnx(onnx);
    graph_ = new ir::Graph(std::move(imported.graph));
    const backend::CompileResult r =
        backend::compile_graph(*graph_, backend::load_default_target(), imported.heads);
    plan_ = plan_dir_->path() / "nemo.wplan";
    backend::write_plan_file(plan_, r.plan_bytes);
  }
  static void TearDownTestSuite() {
    delete graph_;
    delete plan_dir_;
  }

  static replay::ReplayOptions options(const std::string& flight, const fs::path& out) {
    replay::ReplayOptions o;
    o.plan = plan_;
    o.flight_dir = flight_dir(flight);
    o.out_dir = out;
    o.modes = replay::all_modes();
    o.threads = 2;
    return o;
  }

  static inline ScratchDir* plan_dir_ = nullptr;
  static inline ir::Graph* graph_ = nullptr;
  static inline fs::path plan_;
};

std::size_t count_jpegs(const fs::path& flight) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(flight / "images"))
    n += e.path().extension() == ".jpeg" ? 1 : 0;
  return n;
}

// Without a manifest, a plan that carries perception post nodes is replayed
// with its own parameters, not the defaults: here a slower target speed.
TEST_F(Replay, PlanPostNodesGiveTheParametersWithoutAManifest) {
  p::PerceptionParams params;
  params.control.target_speed_mps = 0.75f;
  const backend::CompileResult compiled =
      backend::compile_graph(*graph_, backend::load_default_target());
  ScratchDir dir("post");
  const fs::path plan = dir.path() / "with_post.wplan";
  backend::write_plan_file(plan, backend::with_post_nodes(compiled.plan_bytes, params, ""));

  replay::ReplayOptions o = options("A0", dir.path() / "out_post");
  o.plan = plan;
  const replay::ReplayResult with_post = replay::run_replay(o);
  const replay::ReplayResult defaults = replay::run_replay(options("A0", dir.path() / "out_def"));
  ASSERT_EQ(with_post.records.size(), defaults.records.size());
  float max_post = 0.0f, max_default = 0.0f;
  for (std::size_t i = 0; i < with_post.records.size(); ++i) {
    for (std::size_t m = 0; m < with_post.records[i].modes.size(); ++m) {
      max_post = std::max(max_post, with_post.records[i].modes[m].forward_mps);
      max_default = std::max(max_default, defaults.records[i].modes[m].forward_mps);
    }
  }
  EXPECT_FLOAT_EQ(max_default, 1.5f);
  EXPECT_FLOAT_EQ(max_post, 0.75f);
}

TEST_F(Replay, OneRowPerCameraFrameOnEveryFlight) {
  for (const std::string& name : flight_names()) {
    SCOPED_TRACE(name);
    ScratchDir out("rows");
    const replay::ReplayResult r = replay::run_replay(options(name, out.path()));
    const std::vector<std::string> lines = lines_of(read_text(out.path() / "commands.csv"));
    const std::size_t frames = count_jpegs(flight_dir(name));
    ASSERT_EQ(lines.size(), frames + 1);
    EXPECT_EQ(r.summary.frames, frames);
    // Header: shared columns, then 8 per mode suffixed by the mode.
    EXPECT_EQ(lines[0].rfind(
                  "timestamp_ms,tof_timestamp_ms,raw_steering,raw_collision,steering_fused,", 0),
              0u)
        << lines[0];
    EXPECT_NE(lines[0].find(",forward_mps_local,decision_local"), std::string::npos) << lines[0];
    const std::size_t columns =
        static_cast<std::size_t>(std::count(lines[0].begin(), lines[0].end(), ',')) + 1;
    EXPECT_EQ(columns, 4u + 3u * 8u);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      EXPECT_EQ(static_cast<std::size_t>(std::count(lines[i].begin(), lines[i].end(), ',')) + 1,
                columns)
          << lines[i];
      EXPECT_EQ(lines[i].substr(0, lines[i].find(',')),
                std::to_string(r.records[i - 1].timestamp_ms));
    }
    // Shares add up to the frames in every mode.
    for (const replay::ModeShares& m : r.summary.modes)
      EXPECT_EQ(m.left + m.straight + m.right, frames);
  }
}

// threads 1: decoding inline, network on 1 thread; 2: one decoding worker,
// network on 1 thread; 3: one decoding worker, network on 2 threads.
TEST_F(Replay, RowsIdenticalAcrossRunsAndHostThreads) {
  ScratchDir a("a"), b("b"), c("c"), d("d");
  replay::ReplayOptions o = options("O9", a.path());
  replay::run_replay(o);
  o.out_dir = b.path();
  replay::run_replay(o);
  o.out_dir = c.path();
  o.threads = 1;
  replay::run_replay(o);
  o.out_dir = d.path();
  o.threads = 3;
  replay::run_replay(o);
  const std::string first = read_text(a.path() / "commands.csv");
  EXPECT_EQ(lines_of(first).size(), count_jpegs(flight_dir("O9")) + 1);
  EXPECT_EQ(read_text(b.path() / "commands.csv"), first);
  EXPECT_EQ(read_text(c.path() / "commands.csv"), first);
  EXPECT_EQ(read_text(d.path() / "commands.csv"), first);
}

// Emulate mode runs the plan tile by tile with 8 emulated cores (DMA,
// arenas), about 10x slower than fast mode: compared on every frame of A0
// (152 frames) and on the first 12 frames of the other flights, to keep the
// test binary short (fast mode covers every frame of every flight above).
TEST_F(Replay, EmulateAndFastGiveIdenticalRows) {
  for (const std::string& name : flight_names()) {
    SCOPED_TRACE(name);
    ScratchDir fast("fast"), emu("emu");
    replay::ReplayOptions o = options(name, fast.path());
    o.max_frames = name == "A0" ? 0 : 12;
    replay::run_replay(o);
    o.out_dir = emu.path();
    o.exec_mode = runtime::ExecMode::emulate;
    replay::run_replay(o);
    const std::string rows = read_text(fast.path() / "commands.csv");
    EXPECT_EQ(lines_of(rows).size(), (name == "A0" ? count_jpegs(flight_dir(name)) : 12u) + 1);
    EXPECT_EQ(read_text(emu.path() / "commands.csv"), rows);
  }
}

// The CNN step's raw outputs equal the untiled reference execution of the
// imported graph on the same crop (read independently through formats/).
TEST_F(Replay, RawOutputsEqualTheReferenceExecutorOnTheCrop) {
  ScratchDir out("ref");
  replay::ReplayOptions o = options("A0", out.path());
  o.max_frames = 4;
  const replay::ReplayResult r = replay::run_replay(o);
  const replay::Flight f = replay::read_flight(flight_dir("A0"));
  ASSERT_EQ(r.records.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const formats::GrayImage img = formats::load_network_input(f.camera[i].image, p::CropParams{});
    ir::TensorData in = ir::TensorData::zeros({200, 200, 1}, ir::DType::u8);
    std::memcpy(in.bytes.data(), img.pixels.data(), img.pixels.size());
    const std::vector<ir::TensorData> layers = ir::run_reference(*graph_, in);
    const ir::TensorData& last = layers.back();
    ASSERT_EQ(static_cast<std::size_t>(last.elements()), r.records[i].raw.size());
    for (std::size_t k = 0; k < r.records[i].raw.size(); ++k)
      EXPECT_EQ(r.records[i].raw[k], last.at(k)) << i;
    // The paired ToF frame is the one the row names.
    EXPECT_EQ(r.records[i].tof_timestamp_ms, f.tof[f.camera[i].tof_index].timestamp_ms);
  }
}

TEST_F(Replay, SingleModeColumnsCarryNoSuffixAndFollowThatMode) {
  ScratchDir all("all"), local("local");
  replay::ReplayOptions o = options("R0", all.path());
  o.max_frames = 30;
  const replay::ReplayResult ra = replay::run_replay(o);
  o.out_dir = local.path();
  o.modes = replay::parse_modes("local");
  const replay::ReplayResult rl = replay::run_replay(o);
  const std::vector<std::string> lines = lines_of(read_text(local.path() / "commands.csv"));
  EXPECT_EQ(lines[0],
            "timestamp_ms,tof_timestamp_ms,raw_steering,raw_collision,steering,collision,x_dmax,d_"
            "c_mm,agreement,"
            "yaw_rate_dps,forward_mps,decision");
  ASSERT_EQ(rl.records.size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) {
    const p::PerceptionOutput& a = ra.records[i].modes[2];  // local in "all"
    const p::PerceptionOutput& l = rl.records[i].modes[0];
    EXPECT_EQ(a.yaw_rate_dps, l.yaw_rate_dps);
    EXPECT_EQ(a.forward_mps, l.forward_mps);
    EXPECT_EQ(l.steering, 0.0f);  // local mode ignores the CNN
  }
}

TEST_F(Replay, VideoAndPlotOpenWithOneVideoFramePerCameraFrame) {
  ScratchDir out("video");
  replay::ReplayOptions o = options("O0", out.path());
  o.max_frames = 15;
  o.video = true;
  o.plots = true;
  replay::run_replay(o);
  cv::VideoCapture cap((out.path() / "replay.avi").string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  for (cv::Mat m; cap.read(m);) {
    EXPECT_GT(m.cols, 900);
    EXPECT_GT(m.rows, 500);
    ++frames;
  }
  EXPECT_EQ(frames, 15);
  const cv::Mat plot = cv::imread((out.path() / "commands.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(plot.empty());
  EXPECT_GT(plot.rows, 800);
}

TEST_F(Replay, AFailingReplayLeavesNoOutput) {
  ScratchDir flight("broken"), out("out");
  // Real frames with an undecodable JPEG in the middle.
  const replay::Flight real = replay::read_flight(flight_dir("O0"));
  fs::create_directories(flight.path() / "images");
  for (std::size_t i = 0; i < 6; ++i)
    fs::copy_file(real.camera[i].image, flight.path() / "images" / real.camera[i].image.filename());
  const std::string bad = std::to_string(real.camera[2].timestamp_ms + 1) + ".jpeg";
  write_text(flight.path() / "images" / bad, "\xff\xd8 truncated");
  fs::copy_file(flight_dir("O0") / "state_ToF.csv", flight.path() / "state_ToF.csv");
  write_text(out.path() / "commands.csv", "old\n");
  replay::ReplayOptions o = options("O0", out.path());
  o.flight_dir = flight.path();
  o.video = true;
  o.plots = true;
  try {
    replay::run_replay(o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_data) << e.what();
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(out.path()))
    left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"commands.csv"});  // the old file only, untouched
  EXPECT_EQ(read_text(out.path() / "commands.csv"), "old\n");
}

TEST_F(Replay, ErrorsNameTheFlightOrThePlan) {
  ScratchDir out("err");
  replay::ReplayOptions o = options("O0", out.path());
  o.flight_dir = out.path() / "no-such-flight";
  EXPECT_THROW(replay::run_replay(o), Error);
  o = options("O0", out.path());
  o.plan = out.path() / "missing.wplan";
  try {
    replay::run_replay(o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.wplan"), std::string::npos) << e.what();
  }
  EXPECT_THROW(replay::parse_modes("both"), Error);
  EXPECT_FALSE(fs::exists(out.path() / "commands.csv"));
}

}  // namespace
}  // namespace wren::replay_test
