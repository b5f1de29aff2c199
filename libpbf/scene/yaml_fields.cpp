/// @file yaml_fields.cpp
/// @brief The typed YAML field reader: scalar forms, ranges, choices, names and checked maps.
#include "yaml_fields.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cstdint>

#include "scene_text.hpp"

namespace pbf::scene_yaml {

using scene_text::format_number;

// ------------------------------------------------------------------------------ message text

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

namespace {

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

}  // namespace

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

namespace {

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

bool looks_numeric(const std::string& s) { return is_number_form(s) || is_non_finite_form(s); }

std::optional<bool> parse_bool(const std::string& s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

}  // namespace

std::string describe(const Node& n) {
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) {
    if (n.size() == 0) return "an empty sequence";
    return "a sequence of " + std::to_string(n.size()) + (n.size() == 1 ? " item" : " items");
  }
  if (n.IsScalar()) {
    const std::string s = n.Scalar();
    if (is_plain_scalar(n) && (looks_numeric(s) || parse_bool(s))) return s;
    return scene_yaml::quoted(s);
  }
  return "nothing";
}

// ------------------------------------------------------------------------------ fields

Field Field::item(std::size_t i) const {
  const Node element = node[i];
  const Mark at = element.IsDefined() ? element.GetMark() : mark;
  Field f{file, element, at, path + "[" + std::to_string(i) + "]", locations};
  f.record();
  return f;
}

std::string Range::text() const {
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

double to_number(const Field& f, const Range& range) {
  // The message is made only on a refusal: a baked animation reads a million numbers.
  auto refuse = [&](const char* what) { f.expected(what + range.text()); };
  if (!is_plain_scalar(f.node)) refuse("a number");
  const std::string s = f.node.Scalar();
  if (is_non_finite_form(s)) refuse("a finite number");
  if (!is_number_form(s)) refuse("a number");
  const char* first = s.c_str() + (s[0] == '+' ? 1 : 0);  // from_chars takes no '+'
  double v = 0;
  if (std::from_chars(first, s.c_str() + s.size(), v).ec != std::errc()) {
    refuse("a finite number");  // 1e999 and the like
  }
  if (!range.contains(v)) refuse("a number");
  return v;
}

int to_integer(const Field& f, const Range& range) {
  auto refuse = [&](const char* beyond) { f.expected("an integer" + range.text() + beyond); };
  if (!is_plain_scalar(f.node) || !is_integer_form(f.node.Scalar())) refuse("");
  const std::string s = f.node.Scalar();
  const char* first = s.c_str() + (s[0] == '+' ? 1 : 0);
  long long v = 0;
  const bool parsed = std::from_chars(first, s.c_str() + s.size(), v).ec == std::errc();
  const bool fits = parsed && v >= INT_MIN && v <= INT_MAX;
  if (!fits) {
    // Past int: say so where the stated range alone would not explain the refusal.
    const bool bounded = range.lo > INT_MIN && range.hi < INT_MAX;
    refuse(bounded ? "" : " that fits in 32 bits");
  }
  if (!range.contains(static_cast<double>(v))) refuse("");
  return static_cast<int>(v);
}

bool to_bool(const Field& f) {
  if (is_plain_scalar(f.node)) {
    if (auto b = parse_bool(f.node.Scalar())) return *b;
  }
  f.expected("true or false");
}

Vec3 to_vec3(const Field& f, const Range& range) {
  if (!f.node.IsSequence() || f.node.size() != 3) f.expected("a sequence of 3 numbers");
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) v[i] = to_number(f.item(i), range);
  return v;
}

Vec3 to_position(const Field& f) {
  return to_vec3(f, interval(-scene_limits::kMaxCoordinate, scene_limits::kMaxCoordinate, "[]"));
}

std::size_t to_choice(const Field& f, const std::vector<std::string>& choices) {
  if (f.node.IsScalar()) {
    const auto it = std::find(choices.begin(), choices.end(), f.node.Scalar());
    if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
  }
  std::string problem = "expected one of " + join(choices) + ", got " + describe(f.node);
  if (f.node.IsScalar()) {
    if (auto near = nearest(f.node.Scalar(), choices)) problem += "; did you mean " + scene_yaml::quoted(*near) + "?";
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

MapReader::MapReader(Field self, std::vector<std::string> known)
    : self_(std::move(self)), known_(std::move(known)) {
  if (!self_.node.IsMap()) self_.expected("a map");
  for (std::size_t i = 0; i < self_.node.size(); ++i) add(self_.node.key(i), self_.node.value(i));
}

std::optional<Field> MapReader::get(const std::string& key) const {
  for (const auto& e : entries_) {
    if (e.key.node.Scalar() == key) return e.value;
  }
  return std::nullopt;
}

Field MapReader::require(const std::string& key) const {
  if (auto f = get(key)) return *f;
  self_.fail("missing required key " + scene_yaml::quoted(key));
}

Field MapReader::key_of(const std::string& key) const {
  for (const auto& e : entries_) {
    if (e.key.node.Scalar() == key) return e.key;
  }
  return at(key);
}

Field MapReader::at(const std::string& key) const {
  if (auto f = get(key)) return *f;
  return Field{self_.file, Node(), self_.mark, child_path(key), self_.locations};
}

MapReader MapReader::map(const std::string& key, std::vector<std::string> known) const {
  if (auto f = get(key)) return MapReader(*f, std::move(known));
  return MapReader(at(key), std::move(known), Absent{});
}

std::string MapReader::child_path(const std::string& key) const {
  return self_.path.empty() ? key : self_.path + "." + key;
}

void MapReader::add(const Node& key_node, const Node& value) {
  Field key{self_.file, key_node, key_node.GetMark(), self_.path, self_.locations};
  if (!key_node.IsScalar()) key.expected("a key name");
  const std::string name = key_node.Scalar();
  key.path = child_path(name);
  if (std::find(known_.begin(), known_.end(), name) == known_.end()) {
    if (auto near = nearest(name, known_)) key.fail("unknown key; did you mean " + scene_yaml::quoted(*near) + "?");
    key.fail("unknown key; expected one of " + join(known_));
  }
  for (const auto& e : entries_) {
    if (e.key.node.Scalar() == name) {
      key.fail("duplicate key; first given at " + std::to_string(e.key.mark.line + 1) + ":" +
               std::to_string(e.key.mark.column + 1));
    }
  }
  // An empty value (`key:` and nothing) is reported at its key: there is nothing to point at.
  Mark at = value.GetMark();
  if (value.IsNull() && (at.is_null() || value.Scalar().empty() || at.line != key_node.GetMark().line))
    at = key_node.GetMark();
  const Field field{self_.file, value, at, key.path, self_.locations};
  field.record();
  entries_.push_back(Entry{key, field});
}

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

std::string require_one_of(const MapReader& m, const std::vector<std::string>& kinds) {
  std::vector<std::string> given;
  for (const auto& k : kinds)
    if (m.get(k)) given.push_back(k);
  const std::string one_of = "expected exactly one of " + join(kinds) + ", got ";
  if (given.empty()) m.self().fail(one_of + "none");
  if (given.size() > 1) {
    const Field a = m.key_of(given[0]), b = m.key_of(given[1]);
    (b.mark < a.mark ? a : b).fail(one_of + given[0] + " and " + given[1]);
  }
  return given[0];
}

}  // namespace pbf::scene_yaml
