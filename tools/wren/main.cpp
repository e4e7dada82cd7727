#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.h"
#include "wren/base/error.h"

int main(int argc, char** argv) {
  CLI::App app{"wren: compile, verify and run quantized CNNs for the GAP8 SoC (Bitcraze AI-deck)"};
  app.set_version_flag("--version", "wren 0.1.0");
  app.require_subcommand(1);
  wren::cli::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(wren::ErrorCode::usage);
  } catch (const wren::Error& e) {
    std::fflush(stdout);
    fmt::print(stderr, "wren: error: {}\n", e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "wren: internal error: {}\n", e.what());
    return static_cast<int>(wren::ErrorCode::internal);
  }
  return 0;
}
