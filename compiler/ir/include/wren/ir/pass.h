// Named passes over the IR. Each pass has a name (what --print-after takes),
// a one-line summary and a function that transforms or checks the graph in
// place; it throws wren::Error when the graph is invalid.
//
//   ir::PassHooks hooks{.after_pass = [](const std::string& name, const ir::Graph& g) {
//     if (name == "infer-shapes") fmt::print("{}", ir::to_text(g));
//   }};
//   ir::run_passes(graph, ir::standard_passes(), hooks);
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "wren/ir/ir.h"

namespace wren::ir {

struct Pass {
  std::string name;
  std::string summary;
  std::function<void(Graph&)> run;
};

struct PassHooks {
  // Called after every pass (including the front end's "import") with its name.
  std::function<void(const std::string& pass_name, const Graph&)> after_pass;
};

// The passes every imported graph goes through, in order: "infer-shapes", "prune".
std::vector<Pass> standard_passes();

void run_passes(Graph& graph, const std::vector<Pass>& passes, const PassHooks& hooks = {});

// Hooks printing the graph's text form to stdout after the pass named
// `print_after`; throws Error(usage) when `known_passes` has no such name.
PassHooks print_after_hooks(const std::string& print_after,
                            const std::vector<std::string>& known_passes);

}  // namespace wren::ir
