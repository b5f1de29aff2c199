#pragma once
/// @file yaml_fields.hpp
/// @brief The scene loader's typed YAML field reader: each value carries its file:line:col and
/// key path, is checked for its type and range, and maps refuse unknown and duplicate keys.
///
/// Every refusal is a SceneError naming file:line:col, the key path, what was expected and what
/// was found ("expected a number in (0, 1], got 2"). Private to libpbf/scene/.
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/scene.hpp"
#include "yaml_document.hpp"

namespace pbf::scene_yaml {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A mark (0-based) as a FileLoc (1-based); a null mark gives the file alone.
inline FileLoc file_loc(const std::string& file, const Mark& mark) {
  return mark.is_null() ? FileLoc{file, 0, 0} : FileLoc{file, mark.line + 1, mark.column + 1};
}

// ------------------------------------------------------------------------------ message text

std::string format_vec(const Vec3& v);  ///< "[0, 0.5, 1]"
std::string format_box(const Box& b);   ///< "[0, 0, 0]..[1, 1, 1]"
/// In double quotes, with `"`, `\` and newlines escaped.
std::string quoted(const std::string& s);
std::string join(const std::vector<std::string>& words);  ///< "a, b, c"
/// The choice nearest to `word`, ignoring case, when it is near enough to be a plausible typo of it.
std::optional<std::string> nearest(const std::string& word, const std::vector<std::string>& choices);

/// A scalar written without quotes, block style or tag: a quoted "30" is a string.
inline bool is_plain_scalar(const Node& n) { return n.IsPlain(); }
/// What was found, for "got ...": the scalar as written (quoted if it is a string), or its kind.
std::string describe(const Node& n);

// ------------------------------------------------------------------------------ fields

using Locations = std::map<std::string, FileLoc>;

/// A YAML value together with what an error about it needs: its position and key path.
/// Every field read is recorded in `locations`, so checks made after loading (memory estimates
/// against a device) can still point at the key they are about.
struct Field {
  const std::string* file = nullptr;
  Node node;
  Mark mark;
  std::string path;
  Locations* locations = nullptr;

  FileLoc loc() const { return file_loc(*file, mark); }
  [[noreturn]] void fail(const std::string& problem) const { throw SceneError(loc(), path, problem); }
  [[noreturn]] void expected(const std::string& what) const {
    fail("expected " + what + ", got " + describe(node));
  }
  /// Records the position of a section, a setting or an item of a top-level list; what lies in
  /// a list within a list item (animation keys, a box's corner) is found through its nearest
  /// recorded parent, so a baked animation's million values cost no records.
  void record() const {
    if (locations && path.find('[') == path.rfind('[')) (*locations)[path] = loc();
  }
  /// Element i of a sequence, path `path[i]`.
  Field item(std::size_t i) const;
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
  std::string text() const;
};

inline Range any_value() { return Range{}; }
inline Range at_least(double lo) { return Range{lo, kInf, false, false, {}}; }
/// `brackets` is "[]", "(]", "[)" or "()", as the interval is written.
inline Range interval(double lo, double hi, const char* brackets, std::string note = {}) {
  return Range{lo, hi, brackets[0] == '(', brackets[1] == ')', std::move(note)};
}

// YAML 1.2 core schema forms only: hex, `1_000` or `yes` are neither numbers nor bools here.
double to_number(const Field& f, const Range& range);
int to_integer(const Field& f, const Range& range);
bool to_bool(const Field& f);
/// Each component within `range` (positions: to_position; velocities, gravity: their own bounds).
Vec3 to_vec3(const Field& f, const Range& range);
/// A point of the scene (domain corner, volume, collider, camera), within +-kMaxCoordinate.
Vec3 to_position(const Field& f);
/// Index of the value in `choices`; the error lists them and suggests the nearest.
std::size_t to_choice(const Field& f, const std::vector<std::string>& choices);
/// The scene's name: [A-Za-z0-9_-]+, at most kMaxNameLength characters.
std::string to_name(const Field& f);

// ------------------------------------------------------------------------------ maps

/// A YAML map checked against the keys it may hold: not a map, a duplicate key or an unknown
/// key is an error when it is built. A section that is absent from the file reads as an empty
/// map whose errors (a default that does not fit) point at the enclosing map.
class MapReader {
 public:
  MapReader(Field self, std::vector<std::string> known);

  std::optional<Field> get(const std::string& key) const;
  Field require(const std::string& key) const;
  /// The key itself (for errors about its presence, such as "got both").
  Field key_of(const std::string& key) const;
  /// Where to report a problem with `key`: its value if given, else this map.
  Field at(const std::string& key) const;
  /// The nested map `key`, or an empty one when the file leaves it out.
  MapReader map(const std::string& key, std::vector<std::string> known) const;

  const Field& self() const { return self_; }

 private:
  struct Absent {};
  MapReader(Field self, std::vector<std::string> known, Absent)
      : self_(std::move(self)), known_(std::move(known)) {}

  struct Entry {
    Field key;
    Field value;
  };

  std::string child_path(const std::string& key) const;
  void add(const Node& key_node, const Node& value);

  Field self_;
  std::vector<std::string> known_;
  std::vector<Entry> entries_;
};

/// Reads optional number `key` into `value`. When absent, `value` keeps its default, which is
/// checked too: some ranges come from other keys (a wall amplitude against the domain size).
void opt_number(const MapReader& m, const std::string& key, double& value, const Range& range);
void opt_integer(const MapReader& m, const std::string& key, int& value, const Range& range);
/// An integer, or `auto` (stored as 0: the solver chooses).
void opt_auto_integer(const MapReader& m, const std::string& key, int& value, const Range& range);
void opt_bool(const MapReader& m, const std::string& key, bool& value);
void opt_vec3(const MapReader& m, const std::string& key, Vec3& value, const Range& range);

/// The one of `kinds` the map holds; refuses none or more than one (naming the later of two keys).
std::string require_one_of(const MapReader& m, const std::vector<std::string>& kinds);

}  // namespace pbf::scene_yaml
