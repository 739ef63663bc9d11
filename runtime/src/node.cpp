#include "plcrt/runtime/node.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace plcrt {

Node Node::scalar(std::string text, SourceMark m, bool quoted) {
  Node n;
  n.kind_ = Kind::Scalar;
  n.text_ = std::move(text);
  n.mark_ = std::move(m);
  n.quoted_ = quoted;
  return n;
}
Node Node::list(SourceMark m) {
  Node n;
  n.kind_ = Kind::List;
  n.mark_ = std::move(m);
  return n;
}
Node Node::map(SourceMark m) {
  Node n;
  n.kind_ = Kind::Map;
  n.mark_ = std::move(m);
  return n;
}

const char* Node::kind_name() const {
  switch (kind_) {
    case Kind::Null: return "null";
    case Kind::Scalar: return "scalar";
    case Kind::List: return "list";
    case Kind::Map: return "mapping";
  }
  return "?";
}

const Node* Node::find(const std::string& key) const {
  for (const auto& e : entries_) if (e.key == key) return &e.value;
  return nullptr;
}
Node* Node::find(const std::string& key) {
  for (auto& e : entries_) if (e.key == key) return &e.value;
  return nullptr;
}
const Node::Entry* Node::find_entry(const std::string& key) const {
  for (const auto& e : entries_) if (e.key == key) return &e;
  return nullptr;
}
void Node::set(std::string key, SourceMark key_mark, Node value) {
  for (auto& e : entries_) {
    if (e.key == key) { e.value = std::move(value); e.key_mark = std::move(key_mark); return; }
  }
  entries_.push_back({std::move(key), std::move(key_mark), std::move(value)});
}

bool Node::as_double(double& out) const {
  if (kind_ != Kind::Scalar || text_.empty()) return false;
  const char* b = text_.data();
  const char* e = b + text_.size();
  if (*b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  if (ec == std::errc() && p == e) return std::isfinite(out);
  // YAML spellings of special values are not accepted as parameters: a parameter must be finite.
  return false;
}

bool Node::as_int(long long& out) const {
  if (kind_ != Kind::Scalar || text_.empty()) return false;
  const char* b = text_.data();
  const char* e = b + text_.size();
  if (*b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e;
}

bool Node::as_bool(bool& out) const {
  if (kind_ != Kind::Scalar) return false;
  if (text_ == "true" || text_ == "True" || text_ == "TRUE" || text_ == "on" || text_ == "yes") { out = true; return true; }
  if (text_ == "false" || text_ == "False" || text_ == "FALSE" || text_ == "off" || text_ == "no") { out = false; return true; }
  return false;
}

std::string Node::debug_str(int indent) const {
  std::ostringstream os;
  std::string pad(static_cast<std::size_t>(indent), ' ');
  switch (kind_) {
    case Kind::Null: os << pad << "~\n"; break;
    case Kind::Scalar: os << pad << text_ << "\n"; break;
    case Kind::List:
      for (const auto& i : items_) os << pad << "-\n" << i.debug_str(indent + 2);
      break;
    case Kind::Map:
      for (const auto& e : entries_) os << pad << e.key << ":\n" << e.value.debug_str(indent + 2);
      break;
  }
  return os.str();
}

}  // namespace plcrt
