// The GVSoC build's HyperRAM driver: how an L3 read becomes uDMA transfers
// (hyper_chunks.h, pure logic, checked here on random reads against a plain
// row copy), and a plan that stages weights from L3 built whole-network for
// GAP8 (make build-gvsoc); with GVSOC_SDK set it runs on GVSoC and every
// layer must give the runtime's values.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include "emit_support.h"
#include "hyper_chunks.h"
#include "wren/base/data_path.h"

namespace wren::emit_test {
namespace {

// What the read means: rows of `length` bytes `stride` apart, dense at loc.
std::vector<uint8_t> plain_rows(const std::vector<uint8_t>& ext, const wren_hyper_read_t& r) {
  const uint32_t row = r.length == 0 || r.length > r.size ? r.size : r.length;
  std::vector<uint8_t> out(r.size);
  for (uint32_t i = 0; i < r.size; ++i) out[i] = ext[r.ext + (i / row) * r.stride + i % row];
  return out;
}

TEST(GvsocHyper, ChunksCopyTheRowsOfEveryRead) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 400; ++trial) {
    const uint32_t length = 1 + rng() % (trial % 4 == 0 ? 150000u : 3000u);
    const uint32_t rows = 1 + rng() % 5;
    const uint32_t stride = length + rng() % 64;
    const bool dense = trial % 3 == 0;
    wren_hyper_read_t r{};
    r.ext = rng() % 100;
    r.size = length * rows;
    r.stride = dense ? r.size : stride;
    r.length = dense ? r.size : length;
    std::vector<uint8_t> ext(r.ext + rows * stride + r.size);
    for (uint8_t& b : ext) b = static_cast<uint8_t>(rng());
    std::vector<uint8_t> got(r.size, 0);
    wren_hyper_chunk_t c{};
    uint32_t chunks = 0;
    while (wren_hyper_next_chunk(&r, &c) != 0) {
      ASSERT_GT(c.bytes, 0u);
      ASSERT_LE(c.bytes, WREN_HYPER_MAX_BYTES);
      ASSERT_LE(c.loc + c.bytes, got.size());
      for (uint32_t i = 0; i < c.bytes; ++i) got[c.loc + i] = ext[c.ext + i];
      ASSERT_LT(++chunks, 10000u);
    }
    r.done_bytes = 0;
    EXPECT_EQ(got, plain_rows(ext, r)) << "trial " << trial;
  }
  wren_hyper_read_t empty{};
  wren_hyper_chunk_t c{};
  EXPECT_EQ(wren_hyper_next_chunk(&empty, &c), 0);
}

class GvsocHyperApp : public ::testing::Test {
 protected:
  // dscnn_test in 30 kB of L2: 24064 B of its weights staged from L3. One
  // folder per test: ctest runs them in parallel.
  void SetUp() override {
    dir_ =
        work_dir() / fmt::format("gvsoc_hyper_{}",
                                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    const fs::path model = find_data("models/dory-suite/dscnn_test/model_int.onnx");
    input_ = model.parent_path() / "input.txt";
    const char* repo = std::getenv("WREN_SOURCE_DIR");
    ASSERT_NE(repo, nullptr) << "WREN_SOURCE_DIR (set by ctest) names the repository";
    std::string target = read_text(fs::path(repo) / "models/targets/gap8.toml");
    const std::string targets = fmt::format("\"{}/", (fs::path(repo) / "models/targets").string());
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"reserved_bytes = 65_536",
                                                                       "reserved_bytes = 494_000"},
                                   {"\"models/targets/", targets}}) {
      const std::size_t at = target.find(from);
      ASSERT_NE(at, std::string::npos) << from;
      target.replace(at, from.size(), to);
    }
    std::ofstream(dir_ / "gap8-small-l2.toml") << target;
    ASSERT_EQ(
        run_command(fmt::format("{} compile {} --target {} -o {} -q", wren_cli(), quote(model),
                                quote(dir_ / "gap8-small-l2.toml"), quote(dir_ / "plan.wplan")))
            .exit_code,
        0);
    fs::remove_all(dir_ / "project");
    ASSERT_EQ(
        run_command(fmt::format("{} emit {} -o {} --input {}", wren_cli(),
                                quote(dir_ / "plan.wplan"), quote(dir_ / "project"), quote(input_)))
            .exit_code,
        0);
    ASSERT_EQ(read_text(dir_ / "project" / "net_config.h").find("WREN_L3_BYTES 0u"),
              std::string::npos);
  }

  CommandResult make(const std::string& args) const { return run_make(dir_ / "project", args); }

  fs::path dir_, input_;
};

// The weights, the input and the rows stay out of the program (flash ->
// HyperRAM at start-up); the rows travel as the RV32 compiler laid them out.
TEST_F(GvsocHyperApp, AnL3PlanBuildsWholeNetworkWithTheDriver) {
  for (const char* tool : {"make", "cc", "riscv64-unknown-elf-gcc"}) ASSERT_TRUE(have_tool(tool));
  const CommandResult r = make("build-gvsoc");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const fs::path variant = dir_ / "project" / "build/gvsoc/x2-target/net-l3";
  const CommandResult nm =
      run_command(fmt::format("riscv64-unknown-elf-nm {}", quote(variant / "app.elf")));
  for (const char* symbol : {" wren_gvsoc_hyper_service", " pi_cl_ram_read_wait",
                             " wren_rows_window_load", " wren_port_load_l2"})
    EXPECT_NE(nm.out.find(symbol), std::string::npos) << symbol << "\n" << nm.out;
  for (const char* symbol : {" wren_weights", " wren_input", " wren_tiles", " wren_transfers"})
    EXPECT_EQ(nm.out.find(symbol), std::string::npos) << symbol << "\n" << nm.out;
  ASSERT_EQ(
      make("build/gvsoc/x2-target/net-l3/tiles.bin build/gvsoc/x2-target/net-l3/transfers.bin")
          .exit_code,
      0);
  const std::string header = read_text(dir_ / "project" / "build/gvsoc/l2/gvsoc_l3_build.h");
  EXPECT_NE(header.find("WREN_GVSOC_L2_AREA_BYTES"), std::string::npos) << header;
  EXPECT_GT(fs::file_size(variant / "tiles.bin"), 0u);
  EXPECT_EQ(fs::file_size(dir_ / "project" / "build/gvsoc/l2/l3.bin"), 24064u);
}

TEST_F(GvsocHyperApp, OnGvsocEveryLayerGivesTheRuntimesValues) {
  const char* sdk = std::getenv("GVSOC_SDK");
  if (sdk == nullptr || *sdk == '\0') GTEST_SKIP() << "GVSOC_SDK is not set (docs/gvsoc.md)";
  const CommandResult r = make("run-gvsoc DUMP=1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(
      run_command(fmt::format("{} run {} --input {} --dump {}", wren_cli(),
                              quote(dir_ / "plan.wplan"), quote(input_), quote(dir_ / "dump")))
          .exit_code,
      0);
  int layers = 0;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("dump ", 0) != 0) continue;
    std::istringstream head(line.substr(5));
    int layer = 0;
    std::string name;
    head >> layer >> name;
    std::istringstream values(line.substr(line.find(':') + 1));
    std::istringstream want(read_text(dir_ / "dump" / fmt::format("out_layer{}.txt", layer)));
    std::string row;
    std::getline(want, row);  // the header
    std::vector<int64_t> expected, got;
    while (std::getline(want, row))
      if (!row.empty()) expected.push_back(std::stoll(row));
    for (int64_t v = 0; values >> v;) got.push_back(v);
    EXPECT_EQ(got, expected) << "layer " << layer << " " << name;
    ++layers;
  }
  EXPECT_EQ(layers, 11) << r.out;
}

}  // namespace
}  // namespace wren::emit_test
