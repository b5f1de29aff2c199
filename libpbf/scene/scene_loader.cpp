/// @file scene_loader.cpp
/// @brief YAML scene file -> validated pbf::Scene (scene format v1, as docs/scene-format.md documents it).
///
/// load_scene reads the file within the format's limits (a regular file of at most 1 MiB, one YAML
/// document, no value past 256 characters), then the sections in dependency order; the typed field
/// reader is yaml_fields.hpp, the sections' readers section_readers.hpp. Every refusal is a
/// SceneError naming file:line:col, the key path, what was expected and what was found.
/// Unknown and duplicate keys are errors, so a typo never silently falls back to a default.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/anchor.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "pbf/scene.hpp"
#include "section_readers.hpp"
#include "yaml_fields.hpp"

namespace pbf {
namespace {

using scene_yaml::Field;

/// Refuses a document whose aliases expand it past kMaxExpandedNodes, at the alias that does,
/// before yaml-cpp's tree is walked (its nodes share what an alias names, but every walk over
/// them expands it).
void check_alias_expansion(const std::string& yaml_text, const std::string& file);
/// The file's bytes, refusing what is not a regular file and files past kMaxFileBytes.
std::string read_file(const std::string& path);
/// Refuses any scalar (key or value) longer than kMaxScalarLength.
void check_scalar_lengths(const YAML::Node& root, const std::string& file);
/// The scene the document's root map describes.
Scene read_scene(const Field& root);

}  // namespace

Scene load_scene(const std::string& path) { return load_scene_from_string(read_file(path), path); }

Scene load_scene_from_string(const std::string& yaml_text, const std::string& display_name) {
  std::vector<YAML::Node> documents;
  try {
    check_alias_expansion(yaml_text, display_name);
    documents = YAML::LoadAll(yaml_text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp stops nesting at about 500 levels, with the message "bad file".
    throw SceneError(scene_yaml::file_loc(display_name, e.mark), "",
                     "invalid YAML: nested " + std::to_string(e.depth()) + " levels deep (a scene needs 6)");
  } catch (const YAML::Exception& e) {
    // e.msg is yaml-cpp's message without its own "error at line ..." prefix.
    throw SceneError(scene_yaml::file_loc(display_name, e.mark), "", "invalid YAML: " + e.msg);
  }
  if (documents.empty()) {
    throw SceneError(FileLoc{display_name, 1, 1}, "",
                     R"(empty scene file; expected a map with at least "domain" and "fluid")");
  }
  if (documents.size() > 1) {
    Field{&display_name, documents[1], documents[1].Mark(), ""}.fail(
        "expected a single YAML document, got a second one");
  }
  check_scalar_lengths(documents[0], display_name);
  scene_yaml::Locations locations;
  const Field root{&display_name, documents[0], documents[0].Mark(), "", &locations};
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
  const MapReader top(root, {"version", "name", "output", "solver", "domain", "fluid", "colliders", "emitters", "sinks"});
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
  return scene;
}

// A FIFO would block and /dev/zero never ends: both are refused before reading. Opened
// non-blocking so that even opening a FIFO without a writer returns at once.
std::string read_file(const std::string& path) {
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
                     "expected a scene file of at most " + std::to_string(limit) + " bytes (1 MiB), got " + size);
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

// Counts the nodes of the document as its parser's events arrive, with what each anchor expands
// to, so an alias adds its anchor's whole size at once: linear in the text, however deep the
// aliases nest.
class AliasExpansion : public YAML::EventHandler {
 public:
  explicit AliasExpansion(const std::string& file) : file_(file) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t anchor) override { leaf(anchor); }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const std::uint64_t size = anchor < sizes_.size() ? sizes_[anchor] : 1;
    add(size);
    if (expanded_ > scene_limits::kMaxExpandedNodes)
      throw SceneError(scene_yaml::file_loc(file_, mark), "",
                       "expected a scene of at most " + std::to_string(scene_limits::kMaxExpandedNodes) +
                           " nodes with its aliases expanded, got more at this alias (its anchor expands to " +
                           std::to_string(size) + " nodes)");
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::uint64_t size;
  };
  // Adds n expanded nodes to every open collection (each holds them) and to the document.
  void add(std::uint64_t n) {
    expanded_ += n;
    if (!open_.empty()) open_.back().size += n;
  }
  void anchored(YAML::anchor_t anchor, std::uint64_t size) {
    if (anchor == YAML::NullAnchor) return;
    if (sizes_.size() <= anchor) sizes_.resize(anchor + 1, 1);
    sizes_[anchor] = size;
  }
  void leaf(YAML::anchor_t anchor) {
    add(1);
    anchored(anchor, 1);
  }
  void open(YAML::anchor_t anchor) {
    ++expanded_;
    open_.push_back({anchor, 1});
  }
  void close() {
    const Open done = open_.back();
    open_.pop_back();
    anchored(done.anchor, done.size);
    if (!open_.empty()) open_.back().size += done.size;
  }

  const std::string& file_;
  std::vector<Open> open_;
  std::vector<std::uint64_t> sizes_;  // by anchor id
  std::uint64_t expanded_ = 0;
};

void check_alias_expansion(const std::string& yaml_text, const std::string& file) {
  std::istringstream in(yaml_text);
  YAML::Parser parser(in);
  AliasExpansion expansion(file);
  while (parser.HandleNextDocument(expansion)) {
  }
}

// Checked before the scene is read, so no check or message ever handles a huge value. Walks
// the tree with its own stack.
void check_scalar_lengths(const YAML::Node& root, const std::string& file) {
  struct Pending {
    YAML::Node node;
    std::string path;
  };
  std::vector<Pending> stack{{root, ""}};
  auto check = [&](const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar() || n.Scalar().size() <= scene_limits::kMaxScalarLength) return;
    Field{&file, n, n.Mark(), path}.fail("expected a value of at most " +
                                         std::to_string(scene_limits::kMaxScalarLength) + " characters, got " +
                                         std::to_string(n.Scalar().size()) + " characters");
  };
  while (!stack.empty()) {
    const Pending p = std::move(stack.back());
    stack.pop_back();
    check(p.node, p.path);
    if (p.node.IsSequence()) {
      for (std::size_t i = 0; i < p.node.size(); ++i)
        stack.push_back({p.node[i], p.path + "[" + std::to_string(i) + "]"});
    } else if (p.node.IsMap()) {
      for (const auto& pair : p.node) {
        check(pair.first, p.path);
        const std::string key = pair.first.IsScalar() ? pair.first.Scalar() : "?";
        stack.push_back({pair.second, p.path.empty() ? key : p.path + "." + key});
      }
    }
  }
}

}  // namespace
}  // namespace pbf
