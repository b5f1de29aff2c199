#pragma once
// Paths into the source tree (scenes, test data, goldens), for tests built with PBF_SOURCE_DIR.
#include <string>

namespace pbf::test {

/// `relative` under the source tree, e.g. source_path("tests/data/meshes/cube.obj").
inline std::string source_path(const std::string& relative) { return std::string(PBF_SOURCE_DIR) + "/" + relative; }

}  // namespace pbf::test
