// Shared helpers of the emitter tests: running commands, the shared data,
// and the plans they emit (compiled by the wren CLI into the build folder).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace wren::emit_test {

namespace fs = std::filesystem;

inline std::string quote(const fs::path& p) {
  // Appended piecewise: "'" + s trips GCC 12's -Wrestrict.
  std::string q(1, '\'');
  q.append(p.string());
  q.push_back('\'');
  return q;
}

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
};

// Runs `command` through the shell, capturing stdout (stderr: `err_file`
// when given, else the test's own).
inline CommandResult run_command(const std::string& command, const std::string& err_file = "") {
  std::string full = command;
  if (!err_file.empty()) full.append(" 2> ").append(quote(err_file));
  CommandResult r;
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[65536];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// `make -s -C PROJECT ARGS`, stderr in PROJECT/../make.log, appended to the
// output when make fails.
inline CommandResult run_make(const fs::path& project, const std::string& args) {
  const fs::path log = project.parent_path() / "make.log";
  CommandResult r = run_command("make -s -C " + quote(project) + " " + args, log.string());
  if (r.exit_code != 0) r.out += read_text(log);
  return r;
}

// Fails the test (never skips) when a tool the emitted builds need is missing.
inline ::testing::AssertionResult have_tool(const std::string& tool) {
  if (run_command("command -v " + tool + " > /dev/null 2>&1").exit_code == 0)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << tool << " is not installed: the emitted project's builds need it "
         << "(scripts/install-deps.sh installs gcc-riscv64-unknown-elf, "
         << "picolibc-riscv64-unknown-elf and qemu-system-misc)";
}

inline fs::path work_dir() {
  return fs::path(WREN_EMIT_WORK);
}

inline std::string wren_cli() {
  return WREN_CLI;
}

}  // namespace wren::emit_test
