#include "wren/base/data_path.h"

#include <cstdlib>
#include <optional>

#include "wren/base/error.h"

namespace wren {

namespace {

namespace fs = std::filesystem;

// The first root holding `relative`; `searched` lists the roots tried.
std::optional<fs::path> first_containing(const std::vector<fs::path>& roots,
                                         const fs::path& relative, std::string& searched) {
  for (const auto& root : roots) {
    std::error_code ec;
    auto candidate = root / relative;
    if (fs::exists(candidate, ec)) return candidate.lexically_normal();
    searched += (searched.empty() ? "" : ", ") + root.lexically_normal().string();
  }
  return std::nullopt;
}

}  // namespace

std::vector<fs::path> data_search_path() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("WREN_DATA_DIR"); env != nullptr && *env != '\0') {
    roots.emplace_back(env);
  }
  roots.emplace_back(fs::path(WREN_SOURCE_DIR) / ".." / "shared");
  roots.emplace_back(fs::current_path() / ".." / "shared");
  return roots;
}

fs::path find_data(const fs::path& relative) {
  std::string searched;
  if (auto found = first_containing(data_search_path(), relative, searched)) return *found;
  fail(ErrorCode::io,
       "reference data '{}' not found in the data search path ({}); set WREN_DATA_DIR",
       relative.string(), searched);
}

std::vector<fs::path> own_data_search_path() {
  std::vector<fs::path> roots;
  // Linux names the running binary here; an installed wren keeps its data at
  // a fixed place relative to it, whatever the install prefix.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path()) {
    roots.push_back((exe.parent_path() / WREN_EXE_TO_DATA_DIR).lexically_normal());
  }
  roots.emplace_back(WREN_SOURCE_DIR);
  return roots;
}

fs::path find_own_data(const fs::path& relative) {
  std::string searched;
  if (auto found = first_containing(own_data_search_path(), relative, searched)) return *found;
  fail(ErrorCode::io, "wren's own data file '{}' not found in {} (installed or source tree)",
       relative.string(), searched);
}

}  // namespace wren
