/// @file scene_loader.cpp
/// @brief YAML scene file -> validated pbf::Scene (scene format v1, as the README's Scenes section documents it).
///
/// Every refusal is a SceneError naming file:line:col, the key path, what was expected and
/// what was found. Unknown and duplicate keys are errors, so a typo never silently falls
/// back to a default. yaml-cpp marks are 0-based; FileLoc is 1-based.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pbf/geometry.hpp"
#include "pbf/scene.hpp"
#include "pbf_shared.h"
#include "scene_text.hpp"

namespace pbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Metres. Lets a volume touch the domain walls although its bounds went through decimal text.
constexpr double kInsideTolerance = 1e-9;
constexpr std::size_t kMaxColliders = PBF_MAX_COLLIDERS;  // what the kernels hold

using scene_text::format_number;
using scene_text::kAnimationTypes;
using scene_text::kColliderMotions;
using scene_text::kInterpolations;
using scene_text::kSlips;
using scene_text::kMeshFormats;
using scene_text::kSurfaceMethods;
using scene_text::kWalls;

// ------------------------------------------------------------------------------ text

std::string format_vec(const Vec3& v) {
  return "[" + format_number(v[0]) + ", " + format_number(v[1]) + ", " + format_number(v[2]) + "]";
}

std::string format_box(const Box& b) { return format_vec(b.min) + ".." + format_vec(b.max); }

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') {
      q += "\\n";
      continue;
    }
    q += c;
  }
  return q + "\"";
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

/// Levenshtein distance, ignoring case (so `Solver` is one edit from `solver`).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The choice nearest to `word`, when it is near enough to be a plausible typo of it.
std::optional<std::string> nearest(const std::string& word, const std::vector<std::string>& choices) {
  std::optional<std::string> best;
  std::size_t best_distance = SIZE_MAX;
  for (const auto& c : choices) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) best = c, best_distance = d;
  }
  const std::size_t allowed = std::max<std::size_t>(2, word.size() / 3);
  if (best_distance > allowed || best_distance >= word.size()) return std::nullopt;
  return best;
}

// ------------------------------------------------------------------------------ scalars

// YAML 1.2 core schema forms, matched by hand (a recursive std::regex overflows the stack on a
// long scalar); anything else (hex, `1_000`, `yes`) is not a number or bool here.

bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// Advances i over digits; true when there was at least one.
bool skip_digits(const std::string& s, std::size_t& i) {
  const std::size_t start = i;
  while (i < s.size() && is_digit(s[i])) ++i;
  return i > start;
}

/// [-+]?[0-9]+
bool is_integer_form(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  return skip_digits(s, i) && i == s.size();
}

/// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
bool is_number_form(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    if (!skip_digits(s, i)) return false;
  } else {
    if (!skip_digits(s, i)) return false;
    if (i < s.size() && s[i] == '.') {
      ++i;
      skip_digits(s, i);
    }
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (!skip_digits(s, i)) return false;
  }
  return i == s.size();
}

/// [-+]?\.(inf|Inf|INF) or \.(nan|NaN|NAN)
bool is_non_finite_form(const std::string& s) {
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return true;
  const std::string rest = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? s.substr(1) : s;
  return rest == ".inf" || rest == ".Inf" || rest == ".INF";
}

/// [A-Za-z0-9_-]+
bool is_name_form(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return is_digit(c) || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '-';
  });
}

/// yaml-cpp tags plain scalars "?" and quoted or block scalars "!": a quoted "30" is a string.
bool is_plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

bool looks_numeric(const std::string& s) { return is_number_form(s) || is_non_finite_form(s); }

std::optional<bool> parse_bool(const std::string& s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

/// What was found, for "got ...": the scalar as written (quoted if it is a string), or its kind.
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Sequence:
      if (n.size() == 0) return "an empty sequence";
      return "a sequence of " + std::to_string(n.size()) + (n.size() == 1 ? " item" : " items");
    case YAML::NodeType::Scalar: {
      const std::string& s = n.Scalar();
      if (is_plain_scalar(n) && (looks_numeric(s) || parse_bool(s))) return s;
      return pbf::quoted(s);
    }
    default:
      return "nothing";
  }
}

// ------------------------------------------------------------------------------ fields

using Locations = std::map<std::string, FileLoc>;

/// A YAML value together with what an error about it needs: its position and key path.
/// Every field read is recorded in `locations`, so checks made after loading (memory estimates
/// against a device) can still point at the key they are about.
struct Field {
  const std::string* file = nullptr;
  YAML::Node node;
  YAML::Mark mark;
  std::string path;
  Locations* locations = nullptr;

  FileLoc loc() const {
    return mark.is_null() ? FileLoc{*file, 0, 0} : FileLoc{*file, mark.line + 1, mark.column + 1};
  }
  [[noreturn]] void fail(const std::string& problem) const { throw SceneError(loc(), path, problem); }
  [[noreturn]] void expected(const std::string& what) const {
    fail("expected " + what + ", got " + describe(node));
  }
  void record() const {
    if (locations) (*locations)[path] = loc();
  }
  /// Element i of a sequence, path `path[i]`.
  Field item(std::size_t i) const {
    const YAML::Node element = node[i];
    const YAML::Mark at = element.Mark().is_null() ? mark : element.Mark();
    Field f{file, element, at, path + "[" + std::to_string(i) + "]", locations};
    f.record();
    return f;
  }
};

/// An interval of allowed values; text() is how messages state it, e.g. " in (0, 1000]".
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
  std::string note;  ///< why, when the bounds come from other keys

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const {
    std::string t;
    if (lo > -kInf && hi < kInf) {
      t = std::string(" in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
          (hi_open ? ")" : "]");
    } else if (lo > -kInf) {
      t = (lo_open ? " > " : " >= ") + format_number(lo);
    } else if (hi < kInf) {
      t = (hi_open ? " < " : " <= ") + format_number(hi);
    }
    return note.empty() ? t : t + " (" + note + ")";
  }
};

Range any_value() { return Range{}; }
Range above(double lo) { return Range{lo, kInf, true, false, {}}; }
Range at_least(double lo) { return Range{lo, kInf, false, false, {}}; }
/// `brackets` is "[]", "(]", "[)" or "()", as the interval is written.
Range interval(double lo, double hi, const char* brackets, std::string note = {}) {
  return Range{lo, hi, brackets[0] == '(', brackets[1] == ')', std::move(note)};
}

double to_number(const Field& f, const Range& range) {
  const std::string what = "a number" + range.text();
  if (!is_plain_scalar(f.node)) f.expected(what);
  const std::string& s = f.node.Scalar();
  if (is_non_finite_form(s)) f.expected("a finite number" + range.text());
  if (!is_number_form(s)) f.expected(what);
  const char* first = s.c_str() + (s[0] == '+' ? 1 : 0);  // from_chars takes no '+'
  double v = 0;
  if (std::from_chars(first, s.c_str() + s.size(), v).ec != std::errc()) {
    f.expected("a finite number" + range.text());  // 1e999 and the like
  }
  if (!range.contains(v)) f.expected(what);
  return v;
}

int to_integer(const Field& f, const Range& range) {
  const std::string what = "an integer" + range.text();
  if (!is_plain_scalar(f.node) || !is_integer_form(f.node.Scalar())) f.expected(what);
  const std::string& s = f.node.Scalar();
  const char* first = s.c_str() + (s[0] == '+' ? 1 : 0);
  long long v = 0;
  const bool parsed = std::from_chars(first, s.c_str() + s.size(), v).ec == std::errc();
  const bool fits = parsed && v >= INT_MIN && v <= INT_MAX;
  if (!fits) {
    // Past int: say so where the stated range alone would not explain the refusal.
    const bool bounded = range.lo > INT_MIN && range.hi < INT_MAX;
    f.expected(bounded ? what : what + " that fits in 32 bits");
  }
  if (!range.contains(static_cast<double>(v))) f.expected(what);
  return static_cast<int>(v);
}

bool to_bool(const Field& f) {
  if (is_plain_scalar(f.node)) {
    if (auto b = parse_bool(f.node.Scalar())) return *b;
  }
  f.expected("true or false");
}

/// Each component within `range` (positions: kPosition; velocities, gravity: their own bounds).
Vec3 to_vec3(const Field& f, const Range& range) {
  if (!f.node.IsSequence() || f.node.size() != 3) f.expected("a sequence of 3 numbers");
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) v[i] = to_number(f.item(i), range);
  return v;
}

/// A point of the scene (domain corner, volume, collider, camera), within +-kMaxCoordinate.
Vec3 to_position(const Field& f) {
  return to_vec3(f, interval(-scene_limits::kMaxCoordinate, scene_limits::kMaxCoordinate, "[]"));
}

/// Index of the value in `choices`; the error lists them and suggests the nearest.
std::size_t to_choice(const Field& f, const std::vector<std::string>& choices) {
  if (f.node.IsScalar()) {
    const auto it = std::find(choices.begin(), choices.end(), f.node.Scalar());
    if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
  }
  std::string problem = "expected one of " + join(choices) + ", got " + describe(f.node);
  if (f.node.IsScalar()) {
    if (auto near = nearest(f.node.Scalar(), choices)) problem += "; did you mean " + pbf::quoted(*near) + "?";
  }
  f.fail(problem);
}

// The longest name keeps every file named after it (`.<name>.<frame>.pbfck.tmp...`) within a
// file name's 255 bytes, so a run never fails late with "File name too long".
std::string to_name(const Field& f) {
  const std::string what = "a name matching [A-Za-z0-9_-]+ of at most " +
                           std::to_string(scene_limits::kMaxNameLength) + " characters";
  if (!f.node.IsScalar() || !is_name_form(f.node.Scalar())) f.expected(what);
  if (f.node.Scalar().size() > scene_limits::kMaxNameLength)
    f.fail("expected " + what + ", got " + std::to_string(f.node.Scalar().size()) + " characters");
  return f.node.Scalar();
}

// ------------------------------------------------------------------------------ maps

/// A YAML map checked against the keys it may hold: not a map, a duplicate key or an unknown
/// key is an error when it is built. A section that is absent from the file reads as an empty
/// map whose errors (a default that does not fit) point at the enclosing map.
class MapReader {
 public:
  MapReader(Field self, std::vector<std::string> known) : self_(std::move(self)), known_(std::move(known)) {
    if (!self_.node.IsMap()) self_.expected("a map");
    for (const auto& pair : self_.node) add(pair.first, pair.second);
  }

  std::optional<Field> get(const std::string& key) const {
    for (const auto& e : entries_) {
      if (e.key.node.Scalar() == key) return e.value;
    }
    return std::nullopt;
  }

  Field require(const std::string& key) const {
    if (auto f = get(key)) return *f;
    self_.fail("missing required key " + pbf::quoted(key));
  }

  /// The key itself (for errors about its presence, such as "got both").
  Field key_of(const std::string& key) const {
    for (const auto& e : entries_) {
      if (e.key.node.Scalar() == key) return e.key;
    }
    return at(key);
  }

  /// Where to report a problem with `key`: its value if given, else this map.
  Field at(const std::string& key) const {
    if (auto f = get(key)) return *f;
    return Field{self_.file, YAML::Node(), self_.mark, child_path(key), self_.locations};
  }

  /// The nested map `key`, or an empty one when the file leaves it out.
  MapReader map(const std::string& key, std::vector<std::string> known) const {
    if (auto f = get(key)) return MapReader(*f, std::move(known));
    return MapReader(at(key), std::move(known), Absent{});
  }

  const Field& self() const { return self_; }

 private:
  struct Absent {};
  MapReader(Field self, std::vector<std::string> known, Absent)
      : self_(std::move(self)), known_(std::move(known)) {}

  struct Entry {
    Field key;
    Field value;
  };

  std::string child_path(const std::string& key) const {
    return self_.path.empty() ? key : self_.path + "." + key;
  }

  void add(const YAML::Node& key_node, const YAML::Node& value) {
    Field key{self_.file, key_node, key_node.Mark(), self_.path, self_.locations};
    if (!key_node.IsScalar()) key.expected("a key name");
    const std::string name = key_node.Scalar();
    key.path = child_path(name);
    if (std::find(known_.begin(), known_.end(), name) == known_.end()) {
      if (auto near = nearest(name, known_)) key.fail("unknown key; did you mean " + pbf::quoted(*near) + "?");
      key.fail("unknown key; expected one of " + join(known_));
    }
    for (const auto& e : entries_) {
      if (e.key.node.Scalar() == name) {
        key.fail("duplicate key; first given at " + std::to_string(e.key.mark.line + 1) + ":" +
                 std::to_string(e.key.mark.column + 1));
      }
    }
    // yaml-cpp gives an empty value (`key:` and nothing) the mark of the next token, often on
    // a later line; report such a value at its key instead.
    YAML::Mark at = value.Mark();
    if (value.IsNull() && (at.is_null() || at.line != key_node.Mark().line)) at = key_node.Mark();
    const Field field{self_.file, value, at, key.path, self_.locations};
    field.record();
    entries_.push_back(Entry{key, field});
  }

  Field self_;
  std::vector<std::string> known_;
  std::vector<Entry> entries_;
};

/// Reads optional number `key` into `value`. When absent, `value` keeps its default, which is
/// checked too: some ranges come from other keys (a wall amplitude against the domain size).
void opt_number(const MapReader& m, const std::string& key, double& value, const Range& range) {
  if (auto f = m.get(key)) {
    value = to_number(*f, range);
  } else if (!range.contains(value)) {
    m.at(key).fail("expected a number" + range.text() + ", got " + format_number(value) + " (the default)");
  }
}

void opt_integer(const MapReader& m, const std::string& key, int& value, const Range& range) {
  if (auto f = m.get(key)) value = to_integer(*f, range);
}

/// An integer, or `auto` (stored as 0: the solver chooses).
void opt_auto_integer(const MapReader& m, const std::string& key, int& value, const Range& range) {
  if (auto f = m.get(key)) {
    if (is_plain_scalar(f->node) && f->node.Scalar() == "auto") {
      value = 0;
      return;
    }
    try {
      value = to_integer(*f, range);
    } catch (const SceneError&) {
      f->expected("auto or an integer" + range.text());
    }
  }
}

void opt_bool(const MapReader& m, const std::string& key, bool& value) {
  if (auto f = m.get(key)) value = to_bool(*f);
}

void opt_vec3(const MapReader& m, const std::string& key, Vec3& value, const Range& range) {
  if (auto f = m.get(key)) value = to_vec3(*f, range);
}

// ------------------------------------------------------------------------------ volumes

using scene_limits::kMaxCoordinate;

Box read_min_max(const MapReader& m) {
  Box b;
  b.min = to_position(m.require("min"));
  const Field max = m.require("max");
  b.max = to_position(max);
  for (int a = 0; a < 3; ++a) {
    if (!(b.min[a] < b.max[a])) {
      max.fail("expected every coordinate greater than min " + format_vec(b.min) + ", got " +
               format_vec(b.max));
    }
  }
  return b;
}

/// A `box:` or `sphere:` entry, as fluid volumes and colliders have them.
struct Shape {
  bool is_sphere = false;
  Box box;
  Sphere sphere;
  std::optional<ShapeFile> file;  ///< a mesh or level set
  bool level_set = false;
  Box bounds;   ///< the box, or the sphere's or the file shape's bounding box
  Field field;  ///< the shape's value: errors about the volume point here
};

/// What a file shape needs from the rest of the scene: the lattice spacing for its distance grid,
/// the kernel radius for its band, and the region it may be cut to.
struct ShapeContext {
  const SolverSettings* solver = nullptr;
  const Box* clip = nullptr;     ///< cut the distance grid to this box (grown by the band)
  double domain_extent = 0;      ///< shapes up to 10 x this across are accepted
  std::vector<std::string>* warnings = nullptr;
};

double smallest_extent(const Box& b) {
  return std::min({b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]});
}

double largest_extent(const Box& b) {
  return std::max({b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]});
}

/// The largest signed-distance grid of one shape (4 bytes a voxel, on the host and the device).
constexpr std::size_t kMaxShapeVoxels = std::size_t{1} << 26;

/// A file path relative to the scene file's folder (or the working folder for text scenes).
std::string resolve_path(const Field& f) {
  if (!is_plain_scalar(f.node) || f.node.Scalar().empty()) f.expected("a file name");
  std::filesystem::path p(f.node.Scalar());
  if (p.is_relative()) {
    const std::filesystem::path scene_dir = std::filesystem::path(*f.file).parent_path();
    std::error_code ec;
    if (!scene_dir.empty() && std::filesystem::is_directory(scene_dir, ec)) p = scene_dir / p;
  }
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(p, ec);
  return (ec ? p : absolute).lexically_normal().string();
}

Vec3 to_scale(const Field& f) {
  const Range positive = interval(1e-6, 1e6, "[]");
  if (f.node.IsSequence()) return to_vec3(f, positive);
  const double s = to_number(f, positive);
  return {s, s, s};
}

ShapeFile read_shape_file(const Field& f, bool level_set, const ShapeContext& ctx) {
  const MapReader m(f, level_set ? std::vector<std::string>{"file", "grid", "scale", "rotate", "translate"}
                                 : std::vector<std::string>{"file", "scale", "rotate", "translate"});
  ShapeFile sf;
  const Field file = m.require("file");
  sf.file = resolve_path(file);
  if (auto g = m.get("grid")) {
    if (!is_plain_scalar(g->node) || g->node.Scalar().empty()) g->expected("a grid name");
    sf.grid = g->node.Scalar();
  }
  if (auto sc = m.get("scale")) sf.placement.scale = to_scale(*sc);
  opt_vec3(m, "rotate", sf.placement.rotate, interval(-1e5, 1e5, "[]", "degrees"));
  if (auto t = m.get("translate")) sf.placement.translate = to_position(*t);
  const SolverSettings& solver = *ctx.solver;
  const double voxel = solver.particle_spacing / 2;
  const double band = 2 * solver.particle_spacing + std::max(solver.kernel_radius, 2 * solver.particle_spacing);
  try {
    sf.shape = std::make_shared<const SolidShape>(
        load_solid_shape(sf.file, level_set, sf.grid, sf.placement, voxel, band, ctx.clip, kMaxShapeVoxels,
                         10 * ctx.domain_extent));
  } catch (const GeometryError& e) {
    file.fail(e.what());
  }
  if (!sf.shape->closed() && ctx.warnings) {
    const FileLoc at = file.loc();
    ctx.warnings->push_back(at.file + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " +
                            file.path + ": mesh is not closed (" + std::to_string(sf.shape->open_edges) +
                            " edges with one face): it is a thin shell (unsigned distance), and fluid passes its holes");
  }
  return sf;
}

/// The one of `kinds` the map holds; refuses none or more than one (naming the later of two keys).
std::string require_one_of(const MapReader& m, const std::vector<std::string>& kinds) {
  std::vector<std::string> given;
  for (const auto& k : kinds)
    if (m.get(k)) given.push_back(k);
  const std::string one_of = "expected exactly one of " + join(kinds) + ", got ";
  if (given.empty()) m.self().fail(one_of + "none");
  if (given.size() > 1) {
    const Field a = m.key_of(given[0]), b = m.key_of(given[1]);
    (a.mark.pos > b.mark.pos ? a : b).fail(one_of + given[0] + " and " + given[1]);
  }
  return given[0];
}

/// One of box, sphere and (with a context) mesh or vdb.
Shape read_shape(const MapReader& m, const ShapeContext* files = nullptr) {
  const std::string kind = require_one_of(m, files ? std::vector<std::string>{"box", "sphere", "mesh", "vdb"}
                                                  : std::vector<std::string>{"box", "sphere"});
  Shape s;
  const auto box = m.get("box");
  const auto sphere = m.get("sphere");
  if (box) {
    s.field = *box;
    s.box = read_min_max(MapReader(*box, {"min", "max"}));
    s.bounds = s.box;
    return s;
  }
  if (!sphere) {
    s.level_set = kind == "vdb";
    s.field = *m.get(kind);
    s.file = read_shape_file(s.field, s.level_set, *files);
    s.bounds = s.file->shape->bounds;
    return s;
  }
  s.is_sphere = true;
  s.field = *sphere;
  const MapReader sm(*sphere, {"center", "radius"});
  s.sphere.center = to_position(sm.require("center"));
  s.sphere.radius = to_number(sm.require("radius"), interval(0, kMaxCoordinate, "(]"));
  for (int a = 0; a < 3; ++a) {
    s.bounds.min[a] = s.sphere.center[a] - s.sphere.radius;
    s.bounds.max[a] = s.sphere.center[a] + s.sphere.radius;
  }
  return s;
}

std::string describe_volume(const Shape& s) {
  return (s.is_sphere ? "a sphere reaching " : s.file ? "a shape reaching " : "") + format_box(s.bounds);
}

// An axis-aligned box holds a sphere exactly when it holds the sphere's bounding box.
bool inside(const Box& inner, const Box& outer) {
  for (int a = 0; a < 3; ++a) {
    if (inner.min[a] < outer.min[a] - kInsideTolerance || inner.max[a] > outer.max[a] + kInsideTolerance) {
      return false;
    }
  }
  return true;
}

bool overlaps(const Shape& s, const Box& domain) {
  if (!s.is_sphere) {
    for (int a = 0; a < 3; ++a) {
      if (!(s.bounds.min[a] < domain.max[a] && s.bounds.max[a] > domain.min[a])) return false;
    }
    return true;
  }
  double d2 = 0;  // squared distance from the centre to the nearest point of the domain
  for (int a = 0; a < 3; ++a) {
    const double nearest_point = std::clamp(s.sphere.center[a], domain.min[a], domain.max[a]);
    d2 += (s.sphere.center[a] - nearest_point) * (s.sphere.center[a] - nearest_point);
  }
  return d2 < s.sphere.radius * s.sphere.radius;
}

/// m/s per component: beyond any liquid's speed of sound many times over, well inside float32.
Range velocity_range() { return interval(-1e4, 1e4, "[]"); }

std::vector<FluidVolume> read_fluid(const Field& f, const Box& domain, const SolverSettings& solver,
                                    std::vector<std::string>& warnings) {
  if (!f.node.IsSequence() || f.node.size() == 0) f.expected("a non-empty sequence of fluid volumes");
  // Counted before reading: each volume costs a pass of the lattice fill.
  if (f.node.size() > scene_limits::kMaxFluidVolumes) {
    f.fail("expected at most " + std::to_string(scene_limits::kMaxFluidVolumes) + " fluid volumes, got " +
           std::to_string(f.node.size()));
  }
  std::vector<FluidVolume> volumes;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const MapReader m(f.item(i), {"box", "sphere", "mesh", "vdb", "velocity"});
    const ShapeContext files{&solver, &domain, largest_extent(domain), &warnings};
    const Shape s = read_shape(m, &files);
    if (s.file && !s.file->shape->closed())
      s.field.fail("expected a closed mesh to fill with fluid, got one with " +
                   std::to_string(s.file->shape->open_edges) + " edges that have only one face");
    if (!inside(s.bounds, domain)) {
      s.field.fail("expected a volume inside the domain " + format_box(domain) + ", got " +
                   describe_volume(s));
    }
    FluidVolume v;
    v.shape = s.file ? (s.level_set ? FluidVolume::Shape::Vdb : FluidVolume::Shape::Mesh)
                     : s.is_sphere ? FluidVolume::Shape::Sphere : FluidVolume::Shape::Box;
    if (s.file) v.file = *s.file;
    if (s.is_sphere) v.sphere = s.sphere; else v.box = s.box;
    opt_vec3(m, "velocity", v.velocity, velocity_range());
    volumes.push_back(v);
  }
  return volumes;
}

/// At most this many keys per collider animation.
constexpr std::size_t kMaxAnimationKeys = 10000;

ColliderAnimation read_collider_animation(const Field& f) {
  const MapReader m(f, {"type", "keys", "interpolation", "translate", "rotate", "period"});
  ColliderAnimation a;
  a.type = m.get("keys") ? ColliderAnimation::Type::Keys : ColliderAnimation::Type::Sine;
  if (auto t = m.get("type")) a.type = static_cast<ColliderAnimation::Type>(to_choice(*t, kColliderMotions));
  const Range degrees = interval(-1e5, 1e5, "[]", "degrees");
  const Range offset = interval(-scene_limits::kMaxCoordinate, scene_limits::kMaxCoordinate, "[]");
  if (a.type == ColliderAnimation::Type::Keys) {
    for (const char* k : {"translate", "rotate", "period"})
      if (m.get(k)) m.key_of(k).fail(std::string("\"") + k + "\" belongs to the sine, ramp and compress motions; keys give their own");
    const Field keys = m.require("keys");
    if (!keys.node.IsSequence() || keys.node.size() == 0) keys.expected("a non-empty sequence of keys");
    if (keys.node.size() > kMaxAnimationKeys)
      keys.fail("expected at most " + std::to_string(kMaxAnimationKeys) + " keys, got " + std::to_string(keys.node.size()));
    if (auto i = m.get("interpolation")) a.interpolation = static_cast<ColliderAnimation::Interpolation>(to_choice(*i, kInterpolations));
    for (std::size_t k = 0; k < keys.node.size(); ++k) {
      const MapReader km(keys.item(k), {"time", "translate", "rotate"});
      ColliderAnimation::Key key;
      const Field time = km.require("time");
      const double earliest = a.keys.empty() ? 0.0 : a.keys.back().time;
      key.time = to_number(time, a.keys.empty() ? interval(0, 1e6, "[]")
                                                : interval(earliest, 1e6, "(]", "after the previous key's time"));
      opt_vec3(km, "translate", key.translate, offset);
      opt_vec3(km, "rotate", key.rotate, degrees);
      a.keys.push_back(key);
    }
    return a;
  }
  for (const char* k : {"keys", "interpolation"})
    if (m.get(k)) m.key_of(k).fail(std::string("\"") + k + "\" belongs to keyed motion (type: keys)");
  opt_vec3(m, "translate", a.translate, offset);
  opt_vec3(m, "rotate", a.rotate, degrees);
  opt_number(m, "period", a.period, interval(1e-3, 1e6, "[]"));
  return a;
}

// Colliders may reach through the walls (a block standing on the floor), but must touch the domain.
std::vector<Collider> read_colliders(const Field& f, const Box& domain, const SolverSettings& solver,
                                     std::vector<std::string>& warnings) {
  if (!f.node.IsSequence()) f.expected("a sequence of colliders");
  if (f.node.size() > kMaxColliders) {
    f.fail("expected at most " + std::to_string(kMaxColliders) + " colliders, got " +
           std::to_string(f.node.size()));
  }
  std::vector<Collider> colliders;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const MapReader m(f.item(i), {"box", "sphere", "mesh", "vdb", "friction", "slip", "animation"});
    Collider c;
    if (auto a = m.get("animation")) c.animation = read_collider_animation(*a);
    // A static shape's distance is needed only inside the domain; a moving one's everywhere.
    const ShapeContext files{&solver, c.animation ? nullptr : &domain, largest_extent(domain), &warnings};
    const Shape s = read_shape(m, &files);
    if (!c.animation && !overlaps(s, domain)) {
      s.field.fail("expected a volume overlapping the domain " + format_box(domain) + ", got " +
                   describe_volume(s));
    }
    c.shape = s.file ? (s.level_set ? Collider::Shape::Vdb : Collider::Shape::Mesh)
                     : s.is_sphere ? Collider::Shape::Sphere : Collider::Shape::Box;
    if (s.file) c.file = *s.file;
    if (s.is_sphere) c.sphere = s.sphere; else c.box = s.box;
    opt_number(m, "friction", c.friction, interval(0, 1, "[]"));
    if (auto slip = m.get("slip")) c.no_slip = to_choice(*slip, kSlips) == 0;
    colliders.push_back(c);
  }
  return colliders;
}

// ------------------------------------------------------------------------------ emitters, sinks

/// A disc's bounding box: the centre plus r sqrt(1 - n_a^2) along each axis.
Box disc_bounds(const Vec3& center, const Vec3& normal, double radius) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    const double reach = radius * std::sqrt(std::max(0.0, 1.0 - normal[a] * normal[a]));
    b.min[a] = center[a] - reach;
    b.max[a] = center[a] + reach;
  }
  return b;
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Emitter read_emitter(const Field& f, const Box& domain) {
  const MapReader m(f, {"box", "sphere", "disc", "velocity", "speed", "start", "end"});
  Emitter e;
  Box bounds;
  Field shape_field = m.self();
  require_one_of(m, {"box", "sphere", "disc"});
  const auto disc = m.get("disc");
  if (disc) {
    shape_field = *disc;
    const MapReader dm(*disc, {"center", "normal", "radius"});
    e.shape = Emitter::Shape::Disc;
    e.sphere.center = to_position(dm.require("center"));
    e.sphere.radius = to_number(dm.require("radius"), interval(0, kMaxCoordinate, "(]"));
    if (auto n = dm.get("normal")) {
      const Vec3 normal = to_vec3(*n, interval(-1e6, 1e6, "[]"));
      const double length = std::sqrt(dot(normal, normal));
      if (!(length > 1e-12)) n->fail("expected a non-zero direction, got " + format_vec(normal));
      for (int a = 0; a < 3; ++a) e.normal[a] = normal[a] / length;
    }
    bounds = disc_bounds(e.sphere.center, e.normal, e.sphere.radius);
  } else {
    const Shape s = read_shape(m);
    shape_field = s.field;
    e.shape = s.is_sphere ? Emitter::Shape::Sphere : Emitter::Shape::Box;
    if (s.is_sphere) e.sphere = s.sphere; else e.box = s.box;
    bounds = s.bounds;
  }
  if (!inside(bounds, domain))
    shape_field.fail("expected an emitter inside the domain " + format_box(domain) + ", got " + format_box(bounds));

  const auto velocity = m.get("velocity");
  const auto speed = m.get("speed");
  if (velocity && speed) m.key_of("speed").fail("give either velocity or speed, not both");
  if (speed && !disc) m.key_of("speed").fail("unknown key for a box or sphere emitter (speed is a disc's, along its normal); give velocity");
  if (!velocity && !speed)
    m.self().fail(disc ? R"(missing required key "velocity" or "speed")" : R"(missing required key "velocity")");
  if (speed) {
    const double v = to_number(*speed, interval(0, 1e4, "(]"));
    for (int a = 0; a < 3; ++a) e.velocity[a] = v * e.normal[a];
  } else {
    e.velocity = to_vec3(*velocity, velocity_range());
    if (disc && !(dot(e.velocity, e.normal) > 0))
      velocity->fail("expected a velocity leaving the disc (velocity . normal > 0, normal " + format_vec(e.normal) +
                     "), got " + format_vec(e.velocity));
    if (!disc && !(dot(e.velocity, e.velocity) > 0))
      velocity->fail("expected a non-zero velocity (the emitter refills as its fluid moves out), got " +
                     format_vec(e.velocity));
  }
  opt_number(m, "start", e.start, interval(0, 1e6, "[]"));
  e.end = kInf;
  if (auto end = m.get("end")) e.end = to_number(*end, interval(e.start, 1e6, "(]", "after start"));
  return e;
}

std::vector<Emitter> read_emitters(const Field& f, const Box& domain) {
  if (!f.node.IsSequence()) f.expected("a sequence of emitters");
  if (f.node.size() > scene_limits::kMaxEmitters)
    f.fail("expected at most " + std::to_string(scene_limits::kMaxEmitters) + " emitters, got " +
           std::to_string(f.node.size()));
  std::vector<Emitter> emitters;
  for (std::size_t i = 0; i < f.node.size(); ++i) emitters.push_back(read_emitter(f.item(i), domain));
  return emitters;
}

std::vector<Sink> read_sinks(const Field& f, const Box& domain) {
  if (!f.node.IsSequence()) f.expected("a sequence of sinks");
  if (f.node.size() > scene_limits::kMaxSinks)
    f.fail("expected at most " + std::to_string(scene_limits::kMaxSinks) + " sinks, got " + std::to_string(f.node.size()));
  std::vector<Sink> sinks;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const Shape s = read_shape(MapReader(f.item(i), {"box", "sphere"}));
    if (!overlaps(s, domain))
      s.field.fail("expected a volume overlapping the domain " + format_box(domain) + ", got " + describe_volume(s));
    Sink k;
    k.shape = s.is_sphere ? Sink::Shape::Sphere : Sink::Shape::Box;
    if (s.is_sphere) k.sphere = s.sphere; else k.box = s.box;
    sinks.push_back(k);
  }
  return sinks;
}

// ------------------------------------------------------------------------------ sections

WallAnimation read_animation(const Field& f, const Box& domain) {
  const MapReader m(f, {"type", "wall", "amplitude", "period"});
  WallAnimation anim;
  if (auto t = m.get("type")) anim.type = static_cast<WallAnimation::Type>(to_choice(*t, kAnimationTypes));
  if (auto w = m.get("wall")) anim.wall = static_cast<WallAnimation::Wall>(to_choice(*w, kWalls));

  using Wall = WallAnimation::Wall;
  const bool along_x = anim.wall == Wall::MinX || anim.wall == Wall::MaxX || anim.wall == Wall::BothX;
  const bool both = anim.wall == Wall::BothX || anim.wall == Wall::BothZ;
  const int axis = along_x ? 0 : 2;
  const double extent = domain.max[axis] - domain.min[axis];
  // A wall must not reach the opposite one; two walls moving together must not meet.
  const std::string axis_name = along_x ? "x" : "z";
  const Range amplitude =
      both ? interval(0, extent / 2, "[)", "less than half the domain extent along " + axis_name)
           : interval(0, extent, "[)", "less than the domain extent along " + axis_name);
  opt_number(m, "amplitude", anim.amplitude, amplitude);
  // A millisecond to about eleven days: beyond them the wall's phase t / period is noise or inf.
  opt_number(m, "period", anim.period, interval(1e-3, 1e6, "[]"));
  return anim;
}

Domain read_domain(const Field& f) {
  const MapReader m(f, {"min", "max", "animation"});
  Domain d;
  d.box = read_min_max(m);
  if (auto a = m.get("animation")) d.animation = read_animation(*a, d.box);
  return d;
}

double largest_coordinate(const Box& b) {
  double m = 0;
  for (int a = 0; a < 3; ++a) m = std::max({m, std::abs(b.min[a]), std::abs(b.max[a])});
  return m;
}

/// v rounded to two significant digits, for bounds that messages print ("4e-07", not
/// "4.0000000000000003e-07") and whose exact value does not matter.
double two_digits(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", v);
  return std::strtod(text, nullptr);
}

/// The distance between neighbouring float32 values at x (the device stores positions in float32).
double float32_step(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(std::nextafter(f, std::numeric_limits<float>::infinity())) - f;
}

/// particle_spacing: the kernels' float32 constants (poly6 ~ 1/h^9) stay finite and normal for
/// spacings in [1e-4, 1e3] m, and at least one spacing must fit the domain.
Range spacing_range(const Box& domain) {
  const double extent = smallest_extent(domain);
  return extent <= 1e3 ? interval(1e-4, extent, "[)", "less than the smallest domain extent") : interval(1e-4, 1e3, "[]");
}

/// The device holds positions in float32: a spacing of fewer than kMinSpacingInUlps float32
/// steps at the domain's largest coordinate would put particles on shared positions (a tank
/// near x = 1e6 m has 0.0625 m steps).
void check_float32_resolution(const MapReader& m, double spacing, const Box& domain) {
  const double far = largest_coordinate(domain);
  const double step = float32_step(far);
  const double least = scene_limits::kMinSpacingInUlps * step;
  if (spacing >= least) return;
  char text[160];
  std::snprintf(text, sizeof text,
                "expected a spacing of at least %.3g (%g float32 steps: positions near %g m are %.3g m apart in "
                "float32; move the domain nearer the origin), got ",
                least, scene_limits::kMinSpacingInUlps, far, step);
  m.at("particle_spacing").fail(text + format_number(spacing));
}

SolverSettings read_solver(const MapReader& m, const Box& domain) {
  SolverSettings s;
  opt_auto_integer(m, "substeps", s.substeps, interval(1, 100, "[]"));
  opt_auto_integer(m, "iterations", s.iterations, interval(1, 100, "[]"));
  opt_number(m, "cfl", s.cfl, interval(0, 2, "(]"));
  opt_integer(m, "max_substeps", s.max_substeps, interval(1, 1000, "[]"));
  opt_number(m, "max_density_error", s.max_density_error, interval(0, 0.5, "()"));
  opt_integer(m, "max_iterations", s.max_iterations, interval(1, 1000, "[]"));
  opt_integer(m, "min_iterations", s.min_iterations,
              interval(0, s.max_iterations, "[]", "at most solver.max_iterations"));
  opt_number(m, "chebyshev", s.chebyshev, interval(0, 1, "[)"));
  opt_vec3(m, "gravity", s.gravity, interval(-1e4, 1e4, "[]"));
  opt_number(m, "particle_spacing", s.particle_spacing, spacing_range(domain));
  check_float32_resolution(m, s.particle_spacing, domain);
  s.kernel_radius = 2 * s.particle_spacing;
  opt_number(m, "kernel_radius", s.kernel_radius,
             interval(s.particle_spacing, 4 * s.particle_spacing, "[]", "1 to 4 x particle_spacing"));
  opt_number(m, "rest_density", s.rest_density, interval(0.1, 100000, "[]"));
  // Absent, relaxation stays 0: the solver picks it from the kernel (solver/parameters).
  if (auto r = m.get("relaxation")) s.relaxation = to_number(*r, interval(1e-30, 1e30, "[]"));

  const MapReader ap = m.map("artificial_pressure", {"k", "n", "dq"});
  opt_number(ap, "k", s.artificial_pressure.k, interval(0, 10, "[]"));
  opt_number(ap, "n", s.artificial_pressure.n, interval(1, 8, "[]"));
  opt_number(ap, "dq", s.artificial_pressure.dq, interval(0, 1, "()"));

  opt_number(m, "vorticity", s.vorticity, interval(0, 100, "[]"));
  opt_number(m, "viscosity", s.viscosity, interval(0, 1, "[]"));
  int max_particles = 0;
  opt_auto_integer(m, "max_particles", max_particles, interval(1, 2147483647, "[]"));
  s.max_particles = static_cast<std::uint32_t>(max_particles);
  return s;
}

SurfaceOutput read_surface(const MapReader& m, const SolverSettings& solver, const Box& domain) {
  SurfaceOutput s;
  opt_bool(m, "enabled", s.enabled);
  if (auto f = m.get("method")) s.method = static_cast<SurfaceOutput::Method>(to_choice(*f, kSurfaceMethods));
  opt_number(m, "resolution", s.resolution, interval(0.25, 16, "[]", "voxels per particle spacing"));
  s.voxel_size = solver.particle_spacing / s.resolution;
  // The surfacer indexes voxels within +-2^22 of the origin (surface/rasterize.cpp): the domain's
  // coordinates must stay inside that, with room for the kernel's reach.
  const double coarsest = largest_extent(domain);
  const double finest = two_digits(largest_coordinate(domain) / 4e6);
  if (auto f = m.get("voxel_size")) {
    if (m.get("resolution")) m.key_of("resolution").fail("give either resolution or voxel_size, not both");
    s.voxel_size = to_number(*f, interval(finest, coarsest, "(]",
                                          "more than 1/4000000 of the largest |coordinate|, at most the largest domain extent"));
  }
  s.kernel_scale = solver.kernel_radius / solver.particle_spacing;
  opt_number(m, "kernel_scale", s.kernel_scale, interval(1, 4, "[]", "kernel radius in particle spacings"));
  s.iso = surface_default_iso(s.method);
  opt_number(m, "iso", s.iso, interval(0, 1, "()"));
  opt_integer(m, "smoothing", s.smoothing, interval(0, 100, "[]"));
  opt_bool(m, "density_grid", s.density_grid);
  opt_bool(m, "velocity_grid", s.velocity_grid);
  opt_bool(m, "half_float", s.half_float);
  return s;
}

MeshOutput read_mesh(const MapReader& m) {
  MeshOutput o;
  opt_bool(m, "enabled", o.enabled);
  if (auto f = m.get("formats")) {
    if (!f->node.IsSequence() || f->node.size() == 0) f->expected("a non-empty sequence of ply, vtp, obj");
    o.formats.clear();
    for (std::size_t i = 0; i < f->node.size(); ++i) {
      const auto format = static_cast<MeshOutput::Format>(to_choice(f->item(i), kMeshFormats));
      if (std::find(o.formats.begin(), o.formats.end(), format) != o.formats.end())
        f->item(i).fail("format listed twice");
      o.formats.push_back(format);
    }
  }
  opt_number(m, "adaptivity", o.adaptivity, interval(0, 1, "[]"));
  return o;
}

Camera read_camera(const Field& f) {
  const MapReader m(f, {"position", "look_at", "fov"});
  Camera c;
  c.position = to_position(m.require("position"));
  const Field look_at = m.require("look_at");
  c.look_at = to_position(look_at);
  if (c.look_at == c.position) {
    look_at.fail("expected a point other than position " + format_vec(c.position) + ", got " +
                 format_vec(c.look_at));
  }
  opt_number(m, "fov", c.fov, interval(1, 179, "()"));
  return c;
}

PreviewOutput read_preview(const MapReader& m) {
  PreviewOutput p;
  opt_bool(m, "enabled", p.enabled);
  opt_integer(m, "width", p.width, interval(16, 8192, "[]"));
  opt_integer(m, "height", p.height, interval(16, 8192, "[]"));
  if (auto c = m.get("camera")) p.camera = read_camera(*c);
  return p;
}

/// `format: vtu`, `format: ply` or `format: [vtu, ply]`.
ParticleFormats read_particle_formats(const Field& f) {
  const std::vector<std::string> names = {"vtu", "ply"};
  std::vector<Field> items;
  if (f.node.IsSequence()) {
    if (f.node.size() == 0) f.expected("vtu, ply or a list of them");
    for (std::size_t i = 0; i < f.node.size(); ++i) items.push_back(f.item(i));
  } else {
    items.push_back(f);
  }
  ParticleFormats formats{false, false};
  for (const Field& item : items) {
    bool& on = to_choice(item, names) == 0 ? formats.vtu : formats.ply;
    if (on) item.fail("expected each format once, got " + describe(item.node) + " twice");
    on = true;
  }
  return formats;
}

/// `particles: true | false` or `particles: {enabled, format}`.
void read_particles(const MapReader& m, OutputSettings& o) {
  const std::optional<Field> f = m.get("particles");
  if (!f) return;
  if (!f->node.IsMap()) {
    if (f->node.IsScalar()) {
      o.particles = to_bool(*f);
      return;
    }
    f->expected("true, false or a map {enabled, format}");
  }
  const MapReader p(*f, {"enabled", "format"});
  opt_bool(p, "enabled", o.particles);
  if (auto format = p.get("format")) o.particle_formats = read_particle_formats(*format);
}

OutputSettings read_output(const MapReader& m, const SolverSettings& solver, const Box& domain) {
  OutputSettings o;
  // At least one frame per 100 s: frame times f / fps and the step 1 / (fps x substeps) stay
  // meaningful (fps 1e-320 would make them infinite).
  opt_number(m, "fps", o.fps, interval(0.01, 1000, "[]"));
  opt_integer(m, "frames", o.frames, interval(0, 1000000, "[]"));
  read_particles(m, o);
  o.surface = read_surface(m.map("surface", {"enabled", "method", "resolution", "voxel_size", "kernel_scale", "iso",
                                             "smoothing", "density_grid", "velocity_grid", "half_float"}),
                           solver, domain);
  o.mesh = read_mesh(m.map("mesh", {"enabled", "formats", "adaptivity"}));
  o.preview = read_preview(m.map("preview", {"enabled", "width", "height", "camera"}));
  opt_integer(m, "checkpoint_every", o.checkpoint_every, at_least(0));
  opt_integer(m, "checkpoint_keep", o.checkpoint_keep, at_least(1));
  return o;
}

/// Sections are read in dependency order (domain, then solver, then output), not file order:
/// each check against another key then sees that key's final value.
Scene read_scene(const Field& root) {
  if (!root.node.IsMap()) root.expected(R"(a scene: a map with at least "domain" and "fluid")");
  const MapReader top(root, {"version", "name", "output", "solver", "domain", "fluid", "colliders", "emitters", "sinks"});
  Scene scene;
  if (auto v = top.get("version")) {
    if (to_integer(*v, any_value()) != 1) v->expected("1 (the only scene format version)");
  }
  if (auto n = top.get("name")) scene.name = to_name(*n);
  scene.domain = read_domain(top.require("domain"));
  scene.solver = read_solver(top.map("solver", {"substeps", "iterations", "cfl", "max_substeps",
                                                "max_density_error", "min_iterations", "max_iterations", "chebyshev",
                                                "gravity", "particle_spacing",
                                                "kernel_radius", "rest_density", "relaxation",
                                                "artificial_pressure", "vorticity", "viscosity", "max_particles"}),
                             scene.domain.box);
  scene.output = read_output(top.map("output", {"fps", "frames", "particles", "surface", "mesh", "preview",
                                                "checkpoint_every", "checkpoint_keep"}),
                             scene.solver, scene.domain.box);
  scene.fluid = read_fluid(top.require("fluid"), scene.domain.box, scene.solver, scene.warnings);
  if (auto c = top.get("colliders"))
    scene.colliders = read_colliders(*c, scene.domain.box, scene.solver, scene.warnings);
  if (auto e = top.get("emitters")) scene.emitters = read_emitters(*e, scene.domain.box);
  if (auto k = top.get("sinks")) scene.sinks = read_sinks(*k, scene.domain.box);
  return scene;
}

/// The file's bytes, refusing what is not a regular file (a FIFO would block, /dev/zero never
/// ends) and files past kMaxFileBytes, before reading them. Opened non-blocking so that even
/// opening a FIFO without a writer returns at once.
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

/// Refuses any scalar (key or value) longer than kMaxScalarLength before the scene is read, so
/// no check or message ever handles a huge value. Walks the tree with its own stack.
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

Scene load_scene(const std::string& path) { return load_scene_from_string(read_file(path), path); }

Scene load_scene_from_string(const std::string& yaml_text, const std::string& display_name) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(yaml_text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp stops nesting at about 500 levels, with the message "bad file".
    throw SceneError(FileLoc{display_name, e.mark.line + 1, e.mark.column + 1}, "",
                     "invalid YAML: nested " + std::to_string(e.depth()) + " levels deep (a scene needs 6)");
  } catch (const YAML::Exception& e) {
    // e.msg is yaml-cpp's message without its own "error at line ..." prefix.
    const FileLoc loc = e.mark.is_null() ? FileLoc{display_name, 0, 0}
                                         : FileLoc{display_name, e.mark.line + 1, e.mark.column + 1};
    throw SceneError(loc, "", "invalid YAML: " + e.msg);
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
  Locations locations;
  const Field root{&display_name, documents[0], documents[0].Mark(), "", &locations};
  root.record();
  Scene scene = read_scene(root);
  scene.source = display_name;
  scene.locations = std::move(locations);
  return scene;
}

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

}  // namespace pbf
