/// @file key_location.cpp
/// @brief Key path -> file:line:col, by reading the scene file again with yaml-cpp (only on the
/// error path, so loading keeps no positions around).
#include "pbf/key_location.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <system_error>
#include <vector>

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
    const YAML::Mark mark = node.Mark();
    if (!mark.is_null()) loc = FileLoc{scene.source, mark.line + 1, mark.column + 1};
    node.reset(child(node, step));  // reset rebinds; operator= would overwrite the node itself
  }
  if (node.IsDefined() && !node.Mark().is_null())
    loc = FileLoc{scene.source, node.Mark().line + 1, node.Mark().column + 1};
  return loc;
}

SceneError with_location(const Scene& scene, const SceneError& error) {
  if (error.loc().line > 0) return error;
  return SceneError(locate_key(scene, error.key_path()), error.key_path(), error.problem());
}

}  // namespace pbf
