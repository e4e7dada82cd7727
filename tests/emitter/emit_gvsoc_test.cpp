// The GVSoC build of the emitted application (make build-gvsoc /
// run-gvsoc): without GVSoC, the GAP8 ELFs of a layer alone still build
// (Xpulp hardware loops in the kernels, L2 image from the host build) and
// the run targets say they are skipped; with GVSOC_SDK set, the last layer
// of NEMO PULP-Dronet runs on GVSoC and must give the runtime's values.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

#include "emit_support.h"
#include "wren/base/data_path.h"

namespace wren::emit_test {
namespace {

class EmitGvsoc : public ::testing::Test {
 protected:
  // One folder per test: ctest runs them in parallel.
  void SetUp() override {
    dir_ = work_dir() /
           fmt::format("gvsoc_{}", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    const fs::path model = find_data("models/nemo-dronet/model_int.onnx");
    input_ = model.parent_path() / "input.txt";
    ASSERT_EQ(run_command(fmt::format("{} compile {} -o {} -q", wren_cli(), quote(model),
                                      quote(dir_ / "plan.wplan")))
                  .exit_code,
              0);
    fs::remove_all(dir_ / "project");
    ASSERT_EQ(
        run_command(fmt::format("{} emit {} -o {} --input {}", wren_cli(),
                                quote(dir_ / "plan.wplan"), quote(dir_ / "project"), quote(input_)))
            .exit_code,
        0);
  }

  CommandResult make(const std::string& args) const { return run_make(dir_ / "project", args); }

  fs::path dir_, input_;
  static constexpr int kLastLayer = 14;
};

TEST_F(EmitGvsoc, ALayerAloneBuildsForGap8WithHardwareLoops) {
  for (const char* tool : {"make", "cc", "riscv64-unknown-elf-gcc"}) ASSERT_TRUE(have_tool(tool));
  const CommandResult r = make(fmt::format("build-gvsoc LAYER={}", kLastLayer));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("app.elf"), std::string::npos) << r.out;
  // lp.setup (opcode 0x7B, funct3 4, loop 0): one per 4x2 block (u8, i8).
  const CommandResult d =
      run_command(fmt::format("riscv64-unknown-elf-objdump -d {}",
                              quote(dir_ / "project" / "build/gvsoc/x2-target/common/kernels.o")));
  // (No std::regex: GCC 12's <regex> trips -Wmaybe-uninitialized in the
  // sanitizer build.)
  int loops = 0;
  std::istringstream lines(d.out);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t at = line.find(".4byte");
    if (at == std::string::npos) continue;
    const unsigned long word = std::strtoul(line.c_str() + at + 6, nullptr, 16);
    if ((word & 0xFFFu) == 0x07Bu && ((word >> 12) & 0x7u) == 4u) ++loops;
  }
  EXPECT_EQ(loops, 2) << d.out.substr(0, 2000);
  // The host build wrote the L2 image of every layer.
  for (int i = 0; i <= kLastLayer; ++i)
    EXPECT_TRUE(fs::exists(dir_ / "project" / fmt::format("build/gvsoc/l2/l2-before-{}.bin", i)));
}

TEST_F(EmitGvsoc, RunTargetsAreSkippedWithoutGvsoc) {
  for (const char* target : {"run-gvsoc LAYER=14", "run-gvsoc-layers"}) {
    const CommandResult r = run_command(fmt::format(
        "env -u GVSOC_SDK make -s -C {} {} GVSOC_SDK=", quote(dir_ / "project"), target));
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(r.out.rfind("skipped: GVSOC_SDK is not set", 0), 0u) << r.out;
  }
}

TEST_F(EmitGvsoc, TheLastLayerOnGvsocGivesTheRuntimesValues) {
  const char* sdk = std::getenv("GVSOC_SDK");
  if (sdk == nullptr || *sdk == '\0') GTEST_SKIP() << "GVSOC_SDK is not set (docs/gvsoc.md)";
  const CommandResult r = make(fmt::format("run-gvsoc LAYER={} DUMP=1", kLastLayer));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const CommandResult want =
      run_command(fmt::format("{} run {} --input {} --dump {}", wren_cli(),
                              quote(dir_ / "plan.wplan"), quote(input_), quote(dir_ / "dump")));
  ASSERT_EQ(want.exit_code, 0);
  std::vector<int64_t> expected;
  {
    std::istringstream in(read_text(dir_ / "dump" / fmt::format("out_layer{}.txt", kLastLayer)));
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line))
      if (!line.empty()) expected.push_back(std::stoll(line));
  }
  const std::string marker = fmt::format("dump {} MatMul_155 2:", kLastLayer);
  const std::size_t at = r.out.find(marker);
  ASSERT_NE(at, std::string::npos) << r.out;
  std::istringstream values(r.out.substr(at + marker.size()));
  std::vector<int64_t> got(expected.size());
  for (int64_t& v : got) values >> v;
  EXPECT_EQ(got, expected);
  EXPECT_NE(r.out.find("clock: GVSoC GAP8 cluster cycles"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace wren::emit_test
