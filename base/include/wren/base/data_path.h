// Where wren finds its files. Two kinds, searched separately:
//  - reference data of third parties (models, golden activations, images,
//    flight logs): $WREN_DATA_DIR first, then ../shared next to the source
//    tree, then ../shared relative to the working directory;
//  - wren's own data (models/targets, models/fusion, the model manifests):
//    <directory of the executable>/../share/wren for an installed binary
//    (`cmake --install`), then the source tree a build-tree binary was built
//    from.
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

// Candidate roots of wren's own data in search order (existing or not).
std::vector<std::filesystem::path> own_data_search_path();

// First own-data root that contains `relative` (e.g.
// "models/targets/gap8.toml"); Error(io) naming every place searched.
std::filesystem::path find_own_data(const std::filesystem::path& relative);

}  // namespace wren
