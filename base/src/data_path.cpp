#include "wren/base/data_path.h"

#include <cstdlib>

#include "wren/base/error.h"

namespace wren {

std::vector<std::filesystem::path> data_search_path() {
  std::vector<std::filesystem::path> roots;
  if (const char* env = std::getenv("WREN_DATA_DIR"); env != nullptr && *env != '\0') {
    roots.emplace_back(env);
  }
  roots.emplace_back(std::filesystem::path(WREN_SOURCE_DIR) / ".." / "shared");
  roots.emplace_back(std::filesystem::current_path() / ".." / "shared");
  return roots;
}

std::filesystem::path find_data(const std::filesystem::path& relative) {
  std::string searched;
  for (const auto& root : data_search_path()) {
    std::error_code ec;
    auto candidate = root / relative;
    if (std::filesystem::exists(candidate, ec)) return candidate.lexically_normal();
    searched += (searched.empty() ? "" : ", ") + root.lexically_normal().string();
  }
  fail(ErrorCode::io,
       "reference data '{}' not found in the data search path ({}); set WREN_DATA_DIR",
       relative.string(), searched);
}

}  // namespace wren
