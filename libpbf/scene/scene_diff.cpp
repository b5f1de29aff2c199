/// @file scene_diff.cpp
/// @brief differing_keys: two scenes' canonical YAML compared key by key.
#include <set>
#include <string>
#include <vector>

#include "pbf/scene.hpp"
#include "yaml_document.hpp"

namespace pbf {
namespace {

using scene_yaml::Node;

/// The value of `name` in map `m`, undefined when it has none.
Node value_of(const Node& m, const std::string& name) {
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.key(i).Scalar() == name) return m.value(i);
  return {};
}

void compare(const Node& a, const Node& b, const std::string& path, std::vector<std::string>& keys) {
  if (a.IsMap() && b.IsMap()) {
    std::set<std::string> names;
    for (const Node* m : {&a, &b})
      for (std::size_t i = 0; i < m->size(); ++i) names.insert(m->key(i).Scalar());
    for (const std::string& name : names) {
      const std::string key = path.empty() ? name : path + "." + name;
      const Node x = value_of(a, name), y = value_of(b, name);
      if (!x.IsDefined() || !y.IsDefined()) keys.push_back(key);
      else compare(x, y, key, keys);
    }
  } else if (a.IsSequence() && b.IsSequence() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) compare(a[i], b[i], path + "[" + std::to_string(i) + "]", keys);
  } else if (a.IsSequence() || b.IsSequence() || a.IsMap() || b.IsMap() || a.IsNull() != b.IsNull() ||
             a.Scalar() != b.Scalar() || a.IsPlain() != b.IsPlain()) {
    keys.push_back(path);
  }
}

}  // namespace

std::vector<std::string> differing_keys(const Scene& a, const Scene& b) {
  // to_yaml's own output: within every bound parse_document checks.
  const scene_yaml::ParsedDocument x = scene_yaml::parse_document(to_yaml(a), "scene"),
                                   y = scene_yaml::parse_document(to_yaml(b), "scene");
  std::vector<std::string> keys;
  compare(x.document.root(), y.document.root(), "", keys);
  return keys;
}

}  // namespace pbf
