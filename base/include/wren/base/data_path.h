// Where wren finds third-party reference data (models, golden activations,
// images, flight logs): $WREN_DATA_DIR first, then ../shared next to the
// source tree, then ../shared relative to the working directory.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wren {

// Candidate data roots in search order (existing or not).
std::vector<std::filesystem::path> data_search_path();

// First root that contains `relative`; throws Error(io) naming every place
// searched when none does.
std::filesystem::path find_data(const std::filesystem::path& relative);

}  // namespace wren
