#pragma once
// A format-neutral data tree (null, bool, number, string, list, map) in which every node keeps
// the place it was read from. The diagram loader turns YAML into this; the runtime, the
// parameter conversion and the blocks see only this, never YAML.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"

namespace plcrt {

struct NodeEntry;

class Node {
 public:
  using Entry = NodeEntry;
  enum class Kind { Null, Scalar, List, Map };

  Node() = default;
  static Node scalar(std::string text, SourceMark m, bool quoted = false);
  static Node list(SourceMark m);
  static Node map(SourceMark m);

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::Null; }
  bool is_scalar() const { return kind_ == Kind::Scalar; }
  bool is_list() const { return kind_ == Kind::List; }
  bool is_map() const { return kind_ == Kind::Map; }
  const char* kind_name() const;  // "null", "scalar", "list", "mapping"

  const SourceMark& mark() const { return mark_; }
  void set_mark(SourceMark m) { mark_ = std::move(m); }

  // Scalars keep their text; typed reading (with units) is done by the reader that knows the type.
  const std::string& text() const { return text_; }
  bool quoted() const { return quoted_; }

  // Lists
  const std::vector<Node>& items() const { return items_; }
  std::vector<Node>& items() { return items_; }
  void push(Node n) { items_.push_back(std::move(n)); }

  // Maps keep insertion (file) order; keys are unique (the loader rejects duplicates).
  const std::vector<Entry>& entries() const { return entries_; }
  std::vector<Entry>& entries() { return entries_; }
  const Node* find(const std::string& key) const;
  Node* find(const std::string& key);
  const Entry* find_entry(const std::string& key) const;
  void set(std::string key, SourceMark key_mark, Node value);

  // Scalar helpers (no units): true on success.
  bool as_double(double& out) const;
  bool as_int(long long& out) const;
  bool as_bool(bool& out) const;

  std::string debug_str(int indent = 0) const;

 private:
  Kind kind_ = Kind::Null;
  SourceMark mark_;
  std::string text_;
  bool quoted_ = false;
  std::vector<Node> items_;
  std::vector<Entry> entries_;
};

struct NodeEntry {
  std::string key;
  SourceMark key_mark;
  Node value;
};

// Reads a value written in flow syntax: a scalar, a [list, of, values] (nested), or {} . Used
// for parameter defaults and `--set block.param=value`; returns false on malformed text.
bool parse_flow(const std::string& text, const SourceMark& mark, Node& out);

}  // namespace plcrt
