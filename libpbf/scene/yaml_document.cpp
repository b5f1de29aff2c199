/// @file yaml_document.cpp
/// @brief libyaml's events -> a compact Document, with the scene format's bounds checked as
/// each event arrives.
#include "yaml_document.hpp"

#include <yaml.h>

#include <string_view>
#include <unordered_map>

#include "pbf/scene.hpp"

namespace pbf::scene_yaml {

// ------------------------------------------------------------------------------ Node

bool Node::IsNull() const { return doc_ && doc_->nodes_[index_].kind() == Document::Kind::Null; }
bool Node::IsScalar() const { return doc_ && doc_->nodes_[index_].kind() == Document::Kind::Scalar; }
bool Node::IsSequence() const { return doc_ && doc_->nodes_[index_].kind() == Document::Kind::Sequence; }
bool Node::IsMap() const { return doc_ && doc_->nodes_[index_].kind() == Document::Kind::Map; }
bool Node::IsPlain() const { return IsScalar() && doc_->nodes_[index_].plain(); }

std::string Node::Scalar() const {
  if (!IsScalar() && !IsNull()) return {};
  const Document::Record& r = doc_->nodes_[index_];
  return doc_->text_.substr(r.first, r.count);
}

Mark Node::GetMark() const {
  if (!doc_) return {};
  const Document::Record& r = doc_->nodes_[index_];
  return Mark{static_cast<int>(r.line()), static_cast<int>(r.column)};
}

std::size_t Node::size() const {
  if (IsSequence()) return doc_->nodes_[index_].count;
  if (IsMap()) return doc_->nodes_[index_].count / 2;
  return 0;
}

Node Node::operator[](std::size_t i) const {
  if (!IsSequence() || i >= size()) return {};
  return Node(doc_, doc_->children_[doc_->nodes_[index_].first + i]);
}

Node Node::key(std::size_t i) const {
  if (!IsMap() || i >= size()) return {};
  return Node(doc_, doc_->children_[doc_->nodes_[index_].first + 2 * i]);
}

Node Node::value(std::size_t i) const {
  if (!IsMap() || i >= size()) return {};
  return Node(doc_, doc_->children_[doc_->nodes_[index_].first + 2 * i + 1]);
}

// ------------------------------------------------------------------------------ building

namespace {

/// libyaml's mark (0-based) as a FileLoc (1-based).
FileLoc loc_of(const std::string& file, const yaml_mark_t& m) {
  return FileLoc{file, static_cast<int>(m.line) + 1, static_cast<int>(m.column) + 1};
}

/// The 1-based line and column of byte `offset` of `text` (libyaml's reader errors give an offset).
FileLoc loc_of_offset(const std::string& file, const std::string& text, std::size_t offset) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return FileLoc{file, line, column};
}

bool is_null_form(std::string_view v) { return v.empty() || v == "~" || v == "null" || v == "Null" || v == "NULL"; }

}  // namespace

/// Turns events into Document records. Collections' children are gathered on a stack while
/// they are open and stored together when they close.
class DocumentBuilder {
 public:
  DocumentBuilder(Document& doc, std::size_t text_bytes, const std::string& file, std::size_t max_scalar,
                  std::uint64_t max_alias_nodes)
      : doc_(doc), file_(file), max_scalar_(max_scalar), max_alias_nodes_(max_alias_nodes) {
    // Room for as many nodes as a text of baked keys holds (one in 8 bytes): the arrays are not
    // copied while they grow, and reserved pages that are never written are never resident.
    doc_.nodes_.reserve(text_bytes / 8 + 16);
    doc_.children_.reserve(text_bytes / 8 + 16);
    doc_.text_.reserve(text_bytes / 2 + 16);
  }

  void scalar(const yaml_event_t& e) {
    const auto& s = e.data.scalar;
    if (s.length > max_scalar_) {
      throw SceneError(loc_of(file_, e.start_mark), path(),
                       "expected a value of at most " + std::to_string(max_scalar_) + " characters, got " +
                           std::to_string(s.length) + " characters");
    }
    const char* text = reinterpret_cast<const char*>(s.value);
    const bool plain = s.style == YAML_PLAIN_SCALAR_STYLE && s.tag == nullptr;
    Document::Record r = record(plain && is_null_form(std::string_view(text, s.length)) ? Document::Kind::Null : Document::Kind::Scalar,
                                plain, e.start_mark);
    r.first = static_cast<std::uint32_t>(doc_.text_.size());
    r.count = static_cast<std::uint32_t>(s.length);
    doc_.text_.append(text, s.length);
    add(r, 1, reinterpret_cast<const char*>(s.anchor));
  }

  void open(Document::Kind kind, const yaml_event_t& e, yaml_char_t* anchor) {
    if (static_cast<int>(open_.size()) >= kMaxDepth) {
      throw SceneError(loc_of(file_, e.start_mark), "",
                       "invalid YAML: nested more than " + std::to_string(kMaxDepth) + " levels deep (a scene needs 6)");
    }
    Open o;
    o.record = record(kind, false, e.start_mark);
    if (anchor) o.anchor = reinterpret_cast<const char*>(anchor);
    o.children_from = pending_.size();
    open_.push_back(std::move(o));
  }

  void close() {
    Open o = std::move(open_.back());
    open_.pop_back();
    o.record.first = static_cast<std::uint32_t>(doc_.children_.size());
    o.record.count = static_cast<std::uint32_t>(pending_.size() - o.children_from);
    doc_.children_.insert(doc_.children_.end(), pending_.begin() + static_cast<std::ptrdiff_t>(o.children_from),
                          pending_.end());
    pending_.resize(o.children_from);
    add(o.record, o.expanded, o.anchor.empty() ? nullptr : o.anchor.c_str());
  }

  void alias(const yaml_event_t& e) {
    const std::string name = reinterpret_cast<const char*>(e.data.alias.anchor);
    const auto it = anchors_.find(name);
    if (it == anchors_.end()) {
      throw SceneError(loc_of(file_, e.start_mark), "",
                       "invalid YAML: alias *" + name + " names no anchor before it (or one it is inside)");
    }
    const std::uint64_t size = it->second.expanded;
    added_by_aliases_ += size;
    if (added_by_aliases_ > max_alias_nodes_) {
      throw SceneError(loc_of(file_, e.start_mark), "",
                       "expected aliases to add at most " + std::to_string(max_alias_nodes_) +
                           " nodes to the scene, got more at this alias (its anchor expands to " +
                           std::to_string(size) + " nodes)");
    }
    child(it->second.index, size);
  }

 private:
  struct Open {
    Document::Record record{};
    std::string anchor;
    std::size_t children_from = 0;
    std::uint64_t expanded = 1;  ///< this node and its children, aliases expanded
  };

  Document::Record record(Document::Kind kind, bool plain, const yaml_mark_t& m) const {
    Document::Record r{};
    r.line_kind = static_cast<std::uint32_t>(m.line) << 3 | std::uint32_t(plain) << 2 | static_cast<std::uint32_t>(kind);
    r.column = static_cast<std::uint32_t>(m.column);
    return r;
  }

  // Stores a finished node and hands it to its parent (or makes it the root).
  void add(const Document::Record& r, std::uint64_t expanded, const char* anchor) {
    const auto index = static_cast<std::uint32_t>(doc_.nodes_.size());
    doc_.nodes_.push_back(r);
    if (anchor) anchors_[anchor] = Anchored{index, expanded};  // a later anchor of one name wins
    child(index, expanded);
  }

  void child(std::uint32_t index, std::uint64_t expanded) {
    if (open_.empty()) {
      doc_.root_ = index;
      return;
    }
    pending_.push_back(index);
    open_.back().expanded += expanded;
  }

  // The key path of the node being read, for errors: "solver.substeps", "fluid[2]".
  std::string path() const {
    std::string p;
    for (std::size_t k = 0; k < open_.size(); ++k) {
      const Open& o = open_[k];
      const std::size_t end = k + 1 < open_.size() ? open_[k + 1].children_from : pending_.size();
      const std::size_t n = end - o.children_from;  // its children so far
      if (o.record.kind() == Document::Kind::Sequence) {
        p += "[" + std::to_string(n) + "]";
      } else if (n % 2 == 1) {  // a value: its key is the last child
        const Document::Record& key = doc_.nodes_[pending_[end - 1]];
        p += (p.empty() ? "" : ".") + (key.kind() == Document::Kind::Scalar ? doc_.text_.substr(key.first, key.count) : "?");
      }
    }
    return p;
  }

  Document& doc_;
  const std::string& file_;
  std::size_t max_scalar_;
  std::uint64_t max_alias_nodes_;
  std::vector<Open> open_;
  std::vector<std::uint32_t> pending_;  ///< children of the open collections, innermost last
  struct Anchored {
    std::uint32_t index;
    std::uint64_t expanded;  ///< nodes it holds, aliases expanded
  };
  std::unordered_map<std::string, Anchored> anchors_;
  std::uint64_t added_by_aliases_ = 0;
};

ParsedDocument parse_document(const std::string& text, const std::string& file) {
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) throw SceneError(FileLoc{file, 0, 0}, "", "cannot start the YAML parser");
  struct ParserCloser {
    yaml_parser_t* p;
    ~ParserCloser() { yaml_parser_delete(p); }
  } closer{&parser};
  yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());

  ParsedDocument parsed;
  parsed.empty = true;
  DocumentBuilder builder(parsed.document, text.size(), file, scene_limits::kMaxScalarLength,
                          scene_limits::kMaxAliasNodes);
  for (;;) {
    yaml_event_t event;
    if (!yaml_parser_parse(&parser, &event)) {
      const FileLoc at = parser.error == YAML_READER_ERROR ? loc_of_offset(file, text, parser.problem_offset)
                                                           : loc_of(file, parser.problem_mark);
      std::string problem = parser.problem ? parser.problem : "unreadable";
      if (parser.context) problem = std::string(parser.context) + ", " + problem;
      throw SceneError(at, "", "invalid YAML: " + problem);
    }
    struct EventDeleter {
      yaml_event_t* e;
      ~EventDeleter() { yaml_event_delete(e); }
    } deleter{&event};
    switch (event.type) {
      case YAML_STREAM_END_EVENT:
        return parsed;
      case YAML_DOCUMENT_START_EVENT:
        if (!parsed.empty)
          throw SceneError(loc_of(file, event.start_mark), "", "expected a single YAML document, got a second one");
        parsed.empty = false;
        break;
      case YAML_SCALAR_EVENT:
        builder.scalar(event);
        break;
      case YAML_ALIAS_EVENT:
        builder.alias(event);
        break;
      case YAML_SEQUENCE_START_EVENT:
        builder.open(Document::Kind::Sequence, event, event.data.sequence_start.anchor);
        break;
      case YAML_MAPPING_START_EVENT:
        builder.open(Document::Kind::Map, event, event.data.mapping_start.anchor);
        break;
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT:
        builder.close();
        break;
      default:  // stream start, document end
        break;
    }
  }
}

}  // namespace pbf::scene_yaml
