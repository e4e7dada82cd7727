#include "wren/ir/pass.h"

#include <fmt/format.h>

#include <cstdio>

#include "wren/base/error.h"
#include "wren/ir/infer_shapes.h"
#include "wren/ir/prune.h"
#include "wren/ir/text.h"

namespace wren::ir {

std::vector<Pass> standard_passes() {
  return {
      {"infer-shapes", "check every op's parameters against its tensors and infer output shapes",
       infer_shapes},
      {"prune", "remove ops and tensors that reach no output; renumber tensors", prune},
  };
}

void run_passes(Graph& graph, const std::vector<Pass>& passes, const PassHooks& hooks) {
  for (const Pass& p : passes) {
    p.run(graph);
    if (hooks.after_pass) hooks.after_pass(p.name, graph);
  }
}

PassHooks print_after_hooks(const std::string& print_after,
                            const std::vector<std::string>& known_passes) {
  if (print_after.empty()) return {};
  bool known = false;
  for (const auto& n : known_passes) known |= n == print_after;
  if (!known) {
    fail(ErrorCode::usage, "unknown pass '{}' to print after (passes: {})", print_after,
         fmt::join(known_passes, ", "));
  }
  PassHooks hooks;
  hooks.after_pass = [print_after](const std::string& name, const Graph& g) {
    if (name != print_after) return;
    fmt::print("// IR after pass '{}'\n{}", name, to_text(g));
    std::fflush(stdout);
  };
  return hooks;
}

}  // namespace wren::ir
