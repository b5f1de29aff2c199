/// @file key_location.cpp
/// @brief Key path -> file:line:col: Scene::where from the positions the loader recorded, and
/// locate_key by reading the scene file again with yaml-cpp.
#include "pbf/key_location.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <system_error>
#include <vector>

#include "yaml_fields.hpp"

namespace pbf {
namespace {

/// "fluid[1].box" -> {"fluid", "[1]", "box"}: map keys and sequence indices, outermost first.
std::vector<std::string> path_steps(const std::string& key_path) {
  std::vector<std::string> steps;
  std::string current;
  for (const char c : key_path) {
    if (c == '.' || c == '[') {
      if (!current.empty()) steps.push_back(current);
      current = c == '[' ? "[" : "";
    } else if (c == ']') {
      steps.push_back(current + "]");
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) steps.push_back(current);
  return steps;
}

/// The child of node at one step, or a null node when it is not there.
YAML::Node child(const YAML::Node& node, const std::string& step) {
  if (step.front() == '[') {
    if (!node.IsSequence()) return YAML::Node(YAML::NodeType::Undefined);
    const std::size_t index = std::stoul(step.substr(1, step.size() - 2));
    return index < node.size() ? node[index] : YAML::Node(YAML::NodeType::Undefined);
  }
  if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (const auto& entry : node)
    if (entry.first.IsScalar() && entry.first.Scalar() == step) return entry.second;
  return YAML::Node(YAML::NodeType::Undefined);
}

}  // namespace

FileLoc Scene::where(const std::string& key_path) const {
  std::string path = key_path;
  for (;;) {
    const auto it = locations.find(path);
    if (it != locations.end()) return it->second;
    if (path.empty()) return FileLoc{source, 0, 0};
    const std::size_t cut = path.find_last_of(".[");
    path = cut == std::string::npos ? std::string() : path.substr(0, cut);
  }
}

FileLoc locate_key(const Scene& scene, const std::string& key_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(scene.source, ec)) return FileLoc{scene.source};
  YAML::Node node;
  try {
    node.reset(YAML::LoadFile(scene.source));
  } catch (const YAML::Exception&) {
    return FileLoc{scene.source};  // changed since it was loaded: no better answer
  }
  FileLoc loc{scene.source, 1, 1};
  for (const std::string& step : path_steps(key_path)) {
    if (!node.IsDefined() || node.IsNull()) break;
    if (!node.Mark().is_null()) loc = scene_yaml::file_loc(scene.source, node.Mark());
    node.reset(child(node, step));  // reset rebinds; operator= would overwrite the node itself
  }
  if (node.IsDefined() && !node.Mark().is_null()) loc = scene_yaml::file_loc(scene.source, node.Mark());
  return loc;
}

SceneError with_location(const Scene& scene, const SceneError& error) {
  if (error.loc().line > 0) return error;
  return SceneError(locate_key(scene, error.key_path()), error.key_path(), error.problem());
}

}  // namespace pbf
