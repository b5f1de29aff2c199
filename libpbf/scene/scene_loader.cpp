/// @file scene_loader.cpp
/// @brief YAML scene file -> validated pbf::Scene (scene format v1, as docs/scene-format.md documents it).
///
/// load_scene reads the file within the format's limits (a regular file of at most 32 MiB, one YAML
/// document, no value past 256 characters, bounded aliases) into a compact tree
/// (yaml_document.hpp), then the sections in dependency order; the typed field reader is
/// yaml_fields.hpp, the sections' readers section_readers.hpp. Every refusal is a
/// SceneError naming file:line:col, the key path, what was expected and what was found.
/// Unknown and duplicate keys are errors, so a typo never silently falls back to a default.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

#include "pbf/scene.hpp"
#include "section_readers.hpp"
#include "yaml_document.hpp"
#include "yaml_fields.hpp"

namespace pbf {
namespace {

using scene_yaml::Field;

/// The scene the document's root map describes.
Scene read_scene(const Field& root);

}  // namespace

Scene load_scene(const std::string& path) { return load_scene_from_string(scene_yaml::read_scene_file(path), path); }

Scene load_scene_from_string(const std::string& yaml_text, const std::string& display_name) {
  // Every bound on the text (nesting, aliases, scalar lengths, one document) is checked as it is
  // parsed, so no reader or message ever handles a huge value or an exponential tree.
  const scene_yaml::ParsedDocument parsed = scene_yaml::parse_document(yaml_text, display_name);
  if (parsed.empty) {
    throw SceneError(FileLoc{display_name, 1, 1}, "",
                     R"(empty scene file; expected a map with at least "domain" and "fluid")");
  }
  scene_yaml::Locations locations;
  const scene_yaml::Node document = parsed.document.root();
  const Field root{&display_name, document, document.GetMark(), "", &locations};
  root.record();
  Scene scene = read_scene(root);
  scene.source = display_name;
  scene.locations = std::move(locations);
  return scene;
}

namespace {

/// Sections are read in dependency order (domain, then solver, then output), not file order:
/// each check against another key then sees that key's final value.
Scene read_scene(const Field& root) {
  using namespace scene_yaml;
  if (!root.node.IsMap()) root.expected(R"(a scene: a map with at least "domain" and "fluid")");
  const MapReader top(root, {"version", "name", "output", "solver", "domain", "fluid", "colliders", "emitters", "sinks",
                                 "whitewater"});
  Scene scene;
  if (auto v = top.get("version")) {
    if (to_integer(*v, any_value()) != 1) v->expected("1 (the only scene format version)");
  }
  if (auto n = top.get("name")) scene.name = to_name(*n);
  scene.domain = read_domain(top.require("domain"));
  scene.solver = read_solver(top, scene.domain.box);
  scene.output = read_output(top, scene.solver, scene.domain.box);
  scene.fluid = read_fluid(top.require("fluid"), scene.domain.box, scene.solver, scene.warnings);
  if (auto c = top.get("colliders"))
    scene.colliders = read_colliders(*c, scene.domain.box, scene.solver, scene.warnings);
  if (auto e = top.get("emitters")) scene.emitters = read_emitters(*e, scene.domain.box);
  if (auto k = top.get("sinks")) scene.sinks = read_sinks(*k, scene.domain.box);
  scene.whitewater = read_whitewater(top);
  return scene;
}

}  // namespace

namespace scene_yaml {

// A FIFO would block and /dev/zero never ends: both are refused before reading. Opened
// non-blocking so that even opening a FIFO without a writer returns at once.
std::string read_scene_file(const std::string& path) {
  auto refuse = [&](const std::string& reason) {
    throw SceneError(FileLoc{path, 0, 0}, "", "cannot read scene file (" + reason + ")");
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) refuse(std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0) refuse(std::strerror(errno));
  if (S_ISDIR(info.st_mode)) refuse(std::strerror(EISDIR));
  if (!S_ISREG(info.st_mode)) refuse("not a regular file");
  const std::size_t limit = scene_limits::kMaxFileBytes;
  auto too_large = [&](const std::string& size) {
    throw SceneError(FileLoc{path, 0, 0}, "",
                     "expected a scene file of at most " + std::to_string(limit) + " bytes (" +
                         std::to_string(limit >> 20) + " MiB), got " + size);
  };
  if (static_cast<std::uint64_t>(info.st_size) > limit) too_large(std::to_string(info.st_size) + " bytes");
  std::string text;
  char buf[65536];
  for (;;) {  // to the end, though never past the limit: the file may grow while it is read
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) refuse(std::strerror(errno));
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > limit) too_large("more than that");
  }
  return text;
}

}  // namespace scene_yaml
}  // namespace pbf
