/// @file key_location.cpp
/// @brief Key path -> file:line:col: Scene::where from the positions the loader recorded, and
/// locate_key by reading the scene file again.
#include "pbf/key_location.hpp"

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

/// The child of node at one step, or an undefined node when it is not there.
scene_yaml::Node child(const scene_yaml::Node& node, const std::string& step) {
  if (step.front() == '[') return node[std::stoul(step.substr(1, step.size() - 2))];
  for (std::size_t i = 0; i < node.size(); ++i)
    if (node.key(i).IsScalar() && node.key(i).Scalar() == step) return node.value(i);
  return {};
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
  scene_yaml::ParsedDocument parsed;
  try {
    parsed = scene_yaml::parse_document(scene_yaml::read_scene_file(scene.source), scene.source);
  } catch (const SceneError&) {
    return FileLoc{scene.source};  // not a file (a scene from a string), or changed since it was loaded
  }
  scene_yaml::Node node = parsed.document.root();
  FileLoc loc{scene.source, 1, 1};
  for (const std::string& step : path_steps(key_path)) {
    if (!node.IsDefined() || node.IsNull()) break;
    loc = scene_yaml::file_loc(scene.source, node.GetMark());
    node = child(node, step);
  }
  if (node.IsDefined()) loc = scene_yaml::file_loc(scene.source, node.GetMark());
  return loc;
}

SceneError with_location(const Scene& scene, const SceneError& error) {
  if (error.loc().line > 0) return error;
  return SceneError(locate_key(scene, error.key_path()), error.key_path(), error.problem());
}

}  // namespace pbf
