#pragma once
/// @file yaml_document.hpp
/// @brief A scene file's YAML as a compact, read-only tree, parsed with libyaml's event parser.
///
/// Built in one pass over the parser's events, in time and memory linear in the file: nodes are
/// 16-byte records in one array, scalars' text one shared buffer, and an alias is the node its
/// anchor names (shared, never copied), so a document whose aliases refer to aliases costs no
/// more to hold than its text. What the tree may expand to is bounded as it is built (see
/// parse_document). Private to libpbf/scene/.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pbf/errors.hpp"

namespace pbf::scene_yaml {

/// A position in the file, 0-based (as FileLoc is 1-based); line < 0 is no position.
struct Mark {
  int line = -1;
  int column = -1;
  bool is_null() const { return line < 0; }
  bool operator<(const Mark& o) const { return line < o.line || (line == o.line && column < o.column); }
};

class Document;

/// One node of a Document, by value: undefined (no node), null (`~`, `null` or nothing),
/// a scalar, a sequence or a map. Valid while its Document lives.
class Node {
 public:
  Node() = default;

  bool IsDefined() const { return doc_ != nullptr; }
  bool IsNull() const;
  bool IsScalar() const;
  bool IsSequence() const;
  bool IsMap() const;
  /// A scalar written without quotes, block style or tag: the only form of numbers and bools.
  bool IsPlain() const;
  /// The scalar's text; for a null, what was written ("~", "null" or ""); "" for collections.
  std::string Scalar() const;
  Mark GetMark() const;
  /// Items of a sequence, entries of a map, 0 for anything else.
  std::size_t size() const;
  /// Item i of a sequence (undefined past its end or on any other node).
  Node operator[](std::size_t i) const;
  /// Key and value of entry i of a map.
  Node key(std::size_t i) const;
  Node value(std::size_t i) const;

 private:
  friend class Document;
  Node(const Document* doc, std::uint32_t index) : doc_(doc), index_(index) {}

  const Document* doc_ = nullptr;
  std::uint32_t index_ = 0;
};

class Document {
 public:
  enum class Kind : std::uint8_t { Null, Scalar, Sequence, Map };

  /// The document's root; undefined for a file without a document.
  Node root() const { return nodes_.empty() ? Node() : Node(this, root_); }

 private:
  friend class Node;
  friend class DocumentBuilder;

  /// 16 bytes a node: a 20 MB file of baked keys holds 2.3 million.
  struct Record {
    std::uint32_t line_kind;  ///< line << 3 | plain << 2 | kind
    std::uint32_t column;
    std::uint32_t first, count;  ///< scalars: text offset and length; collections: children
    Kind kind() const { return static_cast<Kind>(line_kind & 3); }
    bool plain() const { return (line_kind >> 2) & 1; }
    std::uint32_t line() const { return line_kind >> 3; }
  };

  std::vector<Record> nodes_;
  std::vector<std::uint32_t> children_;  ///< each collection's children together; maps' as key, value
  std::string text_;
  std::uint32_t root_ = 0;
};

/// The bytes of the scene file at `path`: a regular file of at most scene_limits::kMaxFileBytes,
/// read without blocking (a FIFO or /dev/zero is refused at once). Throws SceneError.
std::string read_scene_file(const std::string& path);

/// The one document of `text`, as libyaml reads it, within the scene format's limits. Throws
/// SceneError (at file:line:col, with no key path) on invalid YAML ("invalid YAML: ..."), on
/// nesting past kMaxDepth, on an alias of an anchor not yet complete, when aliases would add more
/// than scene_limits::kMaxAliasNodes nodes to the document, on a scalar longer than
/// scene_limits::kMaxScalarLength characters (with its key path), and on a second document.
/// An empty file (comments alone) has no document: `empty` is set and the root is undefined.
struct ParsedDocument {
  Document document;
  bool empty = false;
};
ParsedDocument parse_document(const std::string& text, const std::string& file);

constexpr int kMaxDepth = 64;  ///< nested collections; a scene needs 6

}  // namespace pbf::scene_yaml
