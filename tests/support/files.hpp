#pragma once
// Files as tests see them: whole contents read and written, a folder's names, paths in the source tree.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pbf::test {

namespace fs = std::filesystem;

/// The file's bytes; empty when it cannot be read.
inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// Writes `bytes` as the whole file and returns its path.
inline fs::path write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

/// The names of the entries in `dir`, sorted.
inline std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// `relative` under the source tree, e.g. source_path("tests/data/meshes/cube.obj").
inline std::string source_path(const std::string& relative) { return std::string(PBF_SOURCE_DIR) + "/" + relative; }

}  // namespace pbf::test
