#include "plcrt/diagrams/yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace plcrt {
namespace fs = std::filesystem;

namespace {

// Parses a document without building it (to count documents) and remembers where it began.
class NullEvents final : public YAML::EventHandler {
 public:
  YAML::Mark start;
  void OnDocumentStart(const YAML::Mark& m) override { start = m; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Index of the first byte that is not well-formed UTF-8 or is a NUL, or npos. Well-formed as
// in the Unicode Standard, Table 3-7: no overlong forms (C0, C1, E0 80..9F, F0 80..8F), no
// surrogates (ED A0..BF), nothing above U+10FFFF (F4 90.., F5..FF).
std::size_t first_non_text(const std::string& s) {
  const auto* u = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = u[i];
    if (c == 0) return i;
    if (c < 0x80) { ++i; continue; }
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c >= 0xE0 && c <= 0xEF) { len = 3; if (c == 0xE0) lo = 0xA0; if (c == 0xED) hi = 0x9F; }
    else if (c >= 0xF0 && c <= 0xF4) { len = 4; if (c == 0xF0) lo = 0x90; if (c == 0xF4) hi = 0x8F; }
    if (len == 0 || i + len > n) return i;
    if (u[i + 1] < lo || u[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if ((u[i + k] & 0xC0) != 0x80) return i;
    i += len;
  }
  return std::string::npos;
}

// The document as yaml-cpp's parser reports it, in three flat arrays, built from the parser's
// events instead of with YAML::Load. Load builds a YAML::Node graph that costs several hundred
// bytes and a handful of allocations a node (a node, its node_ref and node_data, shared
// pointers into one memory_holder, a tag string); for a 100,000-block diagram that graph was
// most of `plcrt check`'s memory, and it was alive while the plcrt::Node tree was built from it.
// yaml-cpp's own event interface (YAML::Parser::HandleNextDocument with a YAML::EventHandler,
// the one NodeBuilder uses for Load) gives the same events; kept here they cost 24 bytes a node
// and the scalar's bytes, and are dropped as soon as the tree is converted.
//
// It is the graph Load builds, not a copy of it: an alias is the index of its anchored node
// (NodeBuilder pushes the anchored node itself), so an alias bomb stays small here and is
// charged, node by node, when it is converted, exactly as before; a map keeps its key/value
// pairs in document order, duplicates included (NodeBuilder::Pop, node_data::insert_map_pair),
// for the converter to report.
struct RawDoc {
  enum class Kind : std::uint8_t { Null, Scalar, Sequence, Map };
  struct Item {
    Kind kind = Kind::Null;
    bool quoted = false;      // a scalar's tag is "!": a quoted (non-plain) scalar
    int line = -1, col = -1;  // YAML::Mark, 0-based; -1 for an absent document (Mark::null_mark)
    std::uint32_t first = 0;  // Scalar: offset into `text`; Sequence, Map: offset into `kids`
    std::uint32_t count = 0;  // Scalar: bytes; Sequence: items; Map: 2 x pairs (key, value, ...)
  };
  std::vector<Item> items;
  std::vector<std::uint32_t> kids;
  std::string text;
  std::uint32_t root = 0;

  const Item& at(std::uint32_t i) const { return items[i]; }
  std::string scalar(std::uint32_t i) const { return text.substr(items[i].first, items[i].count); }
  bool scalar_is(std::uint32_t i, const char* s) const {
    const Item& it = items[i];
    return it.kind == Kind::Scalar && text.compare(it.first, it.count, s) == 0;
  }
  std::uint32_t kid(std::uint32_t i, std::uint32_t k) const { return kids[items[i].first + k]; }
};

// Builds a RawDoc from the parser's events, as NodeBuilder builds a YAML::Node.
class RawBuilder final : public YAML::EventHandler {
 public:
  explicit RawBuilder(RawDoc& doc) : doc_(doc) { anchors_.push_back(0); }  // anchors start at 1

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { done(create(RawDoc::Kind::Null, m, a)); }
  void OnAlias(const YAML::Mark&, YAML::anchor_t a) override { done(anchors_[a]); }
  void OnScalar(const YAML::Mark& m, const std::string& tag, YAML::anchor_t a, const std::string& value) override {
    const std::uint32_t i = create(RawDoc::Kind::Scalar, m, a);
    auto& it = doc_.items[i];
    it.quoted = tag == "!";
    it.first = static_cast<std::uint32_t>(doc_.text.size());
    it.count = static_cast<std::uint32_t>(value.size());
    doc_.text += value;
    done(i);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    open(create(RawDoc::Kind::Sequence, m, a));
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    open(create(RawDoc::Kind::Map, m, a));
  }
  void OnMapEnd() override { close(); }

 private:
  std::uint32_t create(RawDoc::Kind k, const YAML::Mark& m, YAML::anchor_t a) {
    const auto i = static_cast<std::uint32_t>(doc_.items.size());
    RawDoc::Item it;
    it.kind = k;
    it.line = m.line;
    it.col = m.column;
    doc_.items.push_back(it);
    if (a) anchors_.push_back(i);  // registered before its children, as NodeBuilder does
    return i;
  }
  // An open collection's children wait in `pending_` (one vector for all levels) and move to
  // `kids` in one run when it closes, so each collection's children are contiguous.
  void open(std::uint32_t i) { open_.push_back({i, pending_.size()}); }
  void close() {
    const auto [i, from] = open_.back();
    open_.pop_back();
    auto& it = doc_.items[i];
    it.first = static_cast<std::uint32_t>(doc_.kids.size());
    it.count = static_cast<std::uint32_t>(pending_.size() - from);
    doc_.kids.insert(doc_.kids.end(), pending_.begin() + static_cast<long>(from), pending_.end());
    pending_.resize(from);
    done(i);
  }
  void done(std::uint32_t i) {
    if (open_.empty()) doc_.root = i;
    else pending_.push_back(i);
  }

  RawDoc& doc_;
  std::vector<std::uint32_t> anchors_;
  std::vector<std::pair<std::uint32_t, std::size_t>> open_;
  std::vector<std::uint32_t> pending_;
};

// The subset of YAML that generated and most hand-written diagrams are written in, read
// without yaml-cpp's scanner: block mappings of plain keys, each value on its key's line (a
// plain or simply quoted scalar, or a flow mapping or list of those) or a block mapping below
// it, and comments. yaml-cpp's scanner matches each character against trees of regular
// expressions (YAML::RegEx::Match) and costs about 2,000 instructions a byte (callgrind, a
// chain of 10,000 blocks: 1.0 of 1.8 billion instructions of `plcrt check`), which alone put a
// 100,000-block file over a second.
//
// It feeds the events yaml-cpp's parser would send for the same text, with the same marks, to
// the same RawBuilder; tests/diagrams/plain_yaml_test.cpp compares the two on every YAML file
// of the repository. At the first thing outside the subset (a block list, a multi-line or
// escaped scalar, an anchor, a tag, a tab, a key without a value, a null, anything malformed)
// it gives up, and the text is parsed by yaml-cpp, which also reports every error: the subset
// is only ever a faster way to the same tree, never another reading of a file.
class PlainReader {
 public:
  PlainReader(const std::string& text, RawBuilder& out) : s_(text), out_(out) {}

  bool read() {
    if (s_.compare(0, 3, "\xEF\xBB\xBF") == 0) return false;  // a byte-order mark
    struct Level { int indent; };
    std::vector<Level> open;  // the block mappings, outermost first
    bool pending = false;     // the last key has no value on its line: a mapping follows
    bool any = false;
    for (std::size_t at = 0; at < s_.size(); ++line_) {
      std::size_t eol = s_.find('\n', at);
      if (eol == std::string::npos) eol = s_.size();
      begin_ = at;
      end_ = eol;
      at = eol + 1;
      std::size_t i = begin_;
      while (i < end_ && s_[i] == ' ') ++i;
      if (i == end_ || s_[i] == '#') {
        if (!text_only(i)) return false;
        continue;
      }
      for (std::size_t k = i; k < end_; ++k)
        if (s_[k] == '\t' || s_[k] == '\r') return false;
      const int indent = static_cast<int>(i - begin_);
      if (pending) {
        if (!open.empty() && indent <= open.back().indent) return false;  // `key:` with no value: a null
        if (open.size() >= kMaxDepth) return false;
        out_.OnMapStart(mark(i), kPlain, YAML::NullAnchor, YAML::EmitterStyle::Block);
        open.push_back({indent});
        pending = false;
      } else {
        while (!open.empty() && indent < open.back().indent) {
          out_.OnMapEnd();
          open.pop_back();
        }
        if (open.empty()) {
          if (any || indent != 0) return false;
          out_.OnMapStart(mark(i), kPlain, YAML::NullAnchor, YAML::EmitterStyle::Block);
          open.push_back({indent});
        }
        if (indent != open.back().indent) return false;  // deeper without a key before it: a continuation
      }
      any = true;
      if (!key(i)) return false;
      if (i >= end_ || s_[i] != ':') return false;
      ++i;
      if (i < end_ && s_[i] != ' ') return false;
      while (i < end_ && s_[i] == ' ') ++i;
      if (i == end_ || s_[i] == '#') {
        if (!text_only(i)) return false;
        pending = true;
        continue;
      }
      if (s_[i] == '{' || s_[i] == '[') {
        if (!flow(i, 1)) return false;
      } else if (s_[i] == '"' || s_[i] == '\'') {
        if (!quoted(i)) return false;
      } else if (!plain(i, false)) {
        return false;
      }
      // Only a comment may follow a value, after a blank.
      const std::size_t v = i;
      while (i < end_ && s_[i] == ' ') ++i;
      if (i < end_ && (s_[i] != '#' || i == v || !text_only(i))) return false;
    }
    if (pending || !any) return false;
    while (!open.empty()) {
      out_.OnMapEnd();
      open.pop_back();
    }
    return true;
  }

 private:
  // Deeper nesting is left to yaml-cpp, whose depth guard (YAML::DeepRecursion) has its own message.
  static constexpr std::size_t kMaxDepth = 64;
  // yaml-cpp refuses implicit keys longer than 1024 characters (YAML 1.2 [154]); such a key is
  // left to it.
  static constexpr std::size_t kMaxKey = 1000;

  YAML::Mark mark(std::size_t i) const {
    YAML::Mark m;
    m.pos = static_cast<int>(i);
    m.line = line_;
    m.column = static_cast<int>(i - begin_);
    return m;
  }
  // A comment: printable text to the end of the line (UTF-8 included: first_non_text checked it).
  bool text_only(std::size_t i) const {
    for (; i < end_; ++i)
      if (s_[i] == '\t' || s_[i] == '\r') return false;
    return true;
  }
  static bool key_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '/' || c == '$';
  }
  // The names "~", "null", "Null", "NULL" read as null (yaml-cpp IsNullString), and the words
  // that a YAML 1.1 reader takes for booleans stay text for yaml-cpp too; only the nulls differ.
  static bool is_null(const std::string& t) {
    return t.size() <= 4 && (t == "~" || t == "null" || t == "Null" || t == "NULL");
  }

  bool key(std::size_t& i) {
    const std::size_t b = i;
    if (i >= end_ || !(std::isalnum(static_cast<unsigned char>(s_[i])) || s_[i] == '_' || s_[i] == '$')) return false;
    while (i < end_ && key_char(s_[i])) ++i;
    if (i - b > kMaxKey) return false;
    std::string k = s_.substr(b, i - b);
    if (is_null(k)) return false;
    out_.OnScalar(mark(b), kPlain, YAML::NullAnchor, k);
    return true;
  }
  // A plain scalar: in a block (to the end of the line or a comment) or in a flow collection
  // (to ',', ']' or '}'). Its first character is no indicator, and it holds no ": " or " #"
  // and no flow indicator, so it is the same scalar in YAML 1.1 and 1.2 and for every reader.
  bool plain(std::size_t& i, bool in_flow) {
    const std::size_t b = i;
    const char c0 = s_[i];
    if (!(std::isalnum(static_cast<unsigned char>(c0)) || c0 == '_' || c0 == '.' || c0 == '+' || c0 == '$' || c0 == '/' ||
          c0 == '(' || (c0 == '-' && i + 1 < end_ && s_[i + 1] != ' ' && s_[i + 1] != ',' && s_[i + 1] != ']' && s_[i + 1] != '}')))
      return false;
    std::size_t last = i;  // one past the last non-blank
    for (; i < end_; ++i) {
      const char c = s_[i];
      if (c == ' ') continue;
      if (c == '#' && s_[i - 1] == ' ') break;  // a comment
      if (in_flow && (c == ',' || c == ']' || c == '}')) break;
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u >= 0x7F || c == ':' || c == '[' || c == ']' || c == '{' || c == '}' || c == '#' ||
          (in_flow && c == ','))
        return false;
      last = i + 1;
    }
    std::string t = s_.substr(b, last - b);
    if (is_null(t)) return false;
    i = last;
    out_.OnScalar(mark(b), kPlain, YAML::NullAnchor, t);
    return true;
  }
  // A quoted scalar on one line, without escapes ('\' in "...", '' in '...').
  bool quoted(std::size_t& i) {
    const std::size_t b = i;
    const char q = s_[i];
    const std::size_t e = s_.find(q, i + 1);
    if (e == std::string::npos || e >= end_) return false;
    for (std::size_t k = b + 1; k < e; ++k) {
      const auto u = static_cast<unsigned char>(s_[k]);
      if (u < 0x20 || u >= 0x7F || s_[k] == '\\') return false;
    }
    if (q == '\'' && e + 1 < end_ && s_[e + 1] == '\'') return false;
    i = e + 1;
    out_.OnScalar(mark(b), kQuoted, YAML::NullAnchor, s_.substr(b + 1, e - b - 1));
    return true;
  }
  // A flow mapping or list that closes on its line; its entries as above.
  bool flow(std::size_t& i, std::size_t depth) {
    if (depth > kMaxDepth) return false;
    const bool map = s_[i] == '{';
    const char close = map ? '}' : ']';
    if (map) out_.OnMapStart(mark(i), kPlain, YAML::NullAnchor, YAML::EmitterStyle::Flow);
    else out_.OnSequenceStart(mark(i), kPlain, YAML::NullAnchor, YAML::EmitterStyle::Flow);
    ++i;
    auto blanks = [&] { while (i < end_ && s_[i] == ' ') ++i; };
    blanks();
    if (i < end_ && s_[i] == close) {
      ++i;
    } else {
      while (true) {
        if (i >= end_) return false;
        if (map) {
          if (!key(i) || i + 1 >= end_ || s_[i] != ':' || s_[i + 1] != ' ') return false;
          i += 2;
          blanks();
          if (i >= end_) return false;
        }
        const char c = s_[i];
        if (c == '{' || c == '[') {
          if (!flow(i, depth + 1)) return false;
        } else if (c == '"' || c == '\'') {
          if (!quoted(i)) return false;
        } else if (!plain(i, true)) {
          return false;
        }
        blanks();
        if (i < end_ && s_[i] == ',') {
          ++i;
          blanks();
          if (i >= end_ || s_[i] == close || s_[i] == ',') return false;  // a trailing or empty entry
          continue;
        }
        if (i < end_ && s_[i] == close) {
          ++i;
          break;
        }
        return false;
      }
    }
    if (map) out_.OnMapEnd();
    else out_.OnSequenceEnd();
    return true;
  }

  // yaml-cpp's non-specific tags: "?" for a plain scalar or a collection, "!" for a quoted scalar.
  inline static const std::string kPlain = "?", kQuoted = "!";

  const std::string& s_;
  RawBuilder& out_;
  int line_ = 0;
  std::size_t begin_ = 0, end_ = 0;  // the current line
};

// The first document of `text` (YAML::Load's: its exceptions, and a null node at Mark::null_mark
// when there is none); by the PlainReader when `plain_first` and the text is in its subset.
void load_raw(const std::string& text, RawDoc& doc, bool plain_first) {
  doc = RawDoc();
  // Sized from the text once, not grown by doubling (each step a fresh block of pages, faulted in
  // and copied): a scalar's bytes are at most the text's, and a node takes at least 4 bytes of
  // text in the files this is sized for (more nodes still fit; pages reserved but never written
  // cost no memory).
  auto reserve = [&] {
    doc.text.reserve(text.size());
    doc.items.reserve(text.size() / 4);
    doc.kids.reserve(text.size() / 4);
  };
  reserve();
  if (plain_first) {
    RawBuilder b(doc);
    if (PlainReader(text, b).read()) return;
    doc = RawDoc();
    reserve();
  }
  std::stringstream in(text);
  YAML::Parser parser(in);
  RawBuilder b(doc);
  if (!parser.HandleNextDocument(b)) {
    doc = RawDoc();
    doc.items.emplace_back();
  }
}

// Everything one read (a file and its includes) may still spend.
struct Budget {
  std::size_t nodes = 0, bytes = 0, includes = 0;
  bool exhausted = false;
  std::vector<fs::path> roots;  // canonical include roots
};

std::vector<fs::path> canonical_roots(const std::vector<std::string>& roots) {
  std::vector<fs::path> out;
  for (const auto& r : roots) {
    if (r.empty()) continue;
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(r, ec), ec);
    if (!ec) out.push_back(c);
  }
  return out;
}

bool below(const fs::path& p, const fs::path& root) {
  auto rel = p.lexically_relative(root);
  if (rel.empty()) return false;
  auto first = *rel.begin();
  return first != "..";
}

struct Converter {
  std::shared_ptr<const std::string> file;
  std::string dir;
  Diagnostics& diag;
  const ReadLimits& lim;
  std::vector<std::string>& include_stack;
  Budget& budget;

  SourceMark mark(const YAML::Mark& m) const { return SourceMark{file, m.line + 1, m.column + 1}; }
  SourceMark mark(const RawDoc::Item& m) const { return SourceMark{file, m.line + 1, m.col + 1}; }

  // Charges one node and `text` bytes to the read's budget; false (reported once) when spent.
  bool charge(const SourceMark& m, std::size_t text) {
    if (budget.exhausted) return false;
    ++budget.nodes;
    budget.bytes += text;
    if (budget.nodes > lim.max_nodes) {
      diag.error(m, "the file and its includes expand to more than " + std::to_string(lim.max_nodes) +
                        " nodes (an alias or include bomb?); refusing to read it (limit: ReadLimits::max_nodes)");
      budget.exhausted = true;
    } else if (budget.bytes > lim.max_bytes) {
      diag.error(m, "the file and its includes expand to more than " + std::to_string(lim.max_bytes) +
                        " bytes of text (an alias or include bomb?); refusing to read it (limit: ReadLimits::max_bytes)");
      budget.exhausted = true;
    }
    return !budget.exhausted;
  }

  bool convert(const RawDoc& r, std::uint32_t i, Node& out, int depth) {
    const RawDoc::Item& y = r.at(i);
    SourceMark m = mark(y);
    if (!charge(m, y.kind == RawDoc::Kind::Scalar ? y.count : 0)) return false;
    if (depth > lim.max_depth) {
      diag.error(m, "nesting deeper than " + std::to_string(lim.max_depth) + " levels; refusing to read it");
      return false;
    }
    switch (y.kind) {
      case RawDoc::Kind::Null:
        out = Node();
        out.set_mark(std::move(m));
        return true;
      case RawDoc::Kind::Scalar:
        out = Node::scalar(r.scalar(i), std::move(m), y.quoted);
        return true;
      case RawDoc::Kind::Sequence: {
        out = Node::list(std::move(m));
        out.items().reserve(y.count);
        bool ok = true;
        for (std::uint32_t k = 0; k < y.count; ++k) {
          Node c;
          if (!convert(r, r.kid(i, k), c, depth + 1)) { ok = false; if (budget.exhausted) return false; continue; }
          out.push(std::move(c));
        }
        return ok;
      }
      case RawDoc::Kind::Map: {
        // `{include: path}` alone splices a file.
        if (y.count == 2 && r.scalar_is(r.kid(i, 0), "include")) return include(r, r.kid(i, 1), out, depth);
        out = Node::map(std::move(m));
        out.entries().reserve(y.count / 2);
        bool ok = true;
        // Duplicate keys: a block's few keys are compared in place. In a large mapping (the
        // `blocks:` of a big diagram), where that would be quadratic, the scalar keys are sorted
        // once (stably, so the first of equal keys comes first) and every later copy is marked:
        // the same keys as a set filled in document order would find, without a string and a
        // hash node allocated per key.
        const bool large = y.count > 32;
        std::vector<char> dup;
        if (large) {
          std::vector<std::pair<std::string_view, std::uint32_t>> keys;
          keys.reserve(y.count / 2);
          for (std::uint32_t k = 0; k + 1 < y.count; k += 2)
            if (const auto& kn = r.at(r.kid(i, k)); kn.kind == RawDoc::Kind::Scalar)
              keys.emplace_back(std::string_view(r.text).substr(kn.first, kn.count), k / 2);
          std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
          dup.assign(y.count / 2, 0);
          for (std::size_t k = 1; k < keys.size(); ++k)
            if (keys[k].first == keys[k - 1].first) dup[keys[k].second] = 1;
        }
        for (std::uint32_t k = 0; k + 1 < y.count; k += 2) {
          const std::uint32_t ki = r.kid(i, k);
          const RawDoc::Item& kn = r.at(ki);
          SourceMark km = mark(kn);
          if (kn.kind != RawDoc::Kind::Scalar) {
            diag.error(km, "mapping keys must be plain text, found a " +
                               std::string(kn.kind == RawDoc::Kind::Sequence ? "list" : kn.kind == RawDoc::Kind::Map ? "mapping" : "null"));
            ok = false;
            continue;
          }
          std::string key = r.scalar(ki);
          if (!charge(km, key.size())) return false;
          if (large ? dup[k / 2] != 0 : out.find_entry(key) != nullptr) {
            const auto* first = out.find_entry(key);
            diag.error(km, "duplicate key '" + key + "'" + (first ? " (first at " + first->key_mark.str() + ")" : std::string()) +
                               "; every key may appear once in a mapping");
            ok = false;
            continue;
          }
          Node c;
          if (!convert(r, r.kid(i, k + 1), c, depth + 1)) { ok = false; if (budget.exhausted) return false; }
          out.entries().push_back({std::move(key), std::move(km), std::move(c)});
        }
        return ok;
      }
    }
    return false;
  }

  bool confined(const fs::path& canon, const std::string& written, const SourceMark& m) {
    for (const auto& r : budget.roots)
      if (below(canon, r)) return true;
    std::string roots;
    for (const auto& r : budget.roots) roots += (roots.empty() ? "'" : ", '") + r.string() + "'";
    diag.error(m, "include '" + written + "' resolves to '" + canon.string() + "', outside " +
                      (roots.empty() ? std::string("every allowed folder") : "the allowed folders (" + roots + ")") +
                      "; includes are confined to the diagram's folder tree and PLCRT_INCLUDE_PATH "
                      "(add a folder to PLCRT_INCLUDE_PATH to allow it)");
    return false;
  }

  bool include(const RawDoc& r, std::uint32_t vi, Node& out, int depth) {
    const RawDoc::Item& v = r.at(vi);
    SourceMark m = mark(v);
    if (v.kind != RawDoc::Kind::Scalar || v.count == 0) {
      diag.error(m, "'include' expects a file path relative to this file");
      return false;
    }
    const std::string written = r.scalar(vi);
    if (static_cast<int>(include_stack.size()) >= lim.max_include_depth) {
      diag.error(m, "includes nested deeper than " + std::to_string(lim.max_include_depth) + " files");
      return false;
    }
    fs::path p = fs::path(written);
    if (p.is_relative()) p = fs::path(dir) / p;
    std::error_code ec;
    fs::path canon = fs::weakly_canonical(fs::absolute(p, ec), ec);
    if (ec) canon = fs::absolute(p).lexically_normal();
    if (!confined(canon, written, m)) return false;
    if (++budget.includes > lim.max_includes) {
      if (!budget.exhausted)
        diag.error(m, "the file and its includes expand to more than " + std::to_string(lim.max_includes) +
                          " included files (an include bomb?); refusing to read it (limit: ReadLimits::max_includes)");
      budget.exhausted = true;
      return false;
    }
    std::string key = canon.string();
    for (const auto& s : include_stack) {
      if (s == key) {
        diag.error(m, "include cycle: '" + written + "' is already being read");
        return false;
      }
    }
    const std::string ext = p.extension().string();
    Diagnostics local;
    bool ok;
    include_stack.push_back(key);
    if (ext == ".csv") {
      ok = read_csv(p.string(), out, local, m);
    } else {
      std::string text;
      ok = read_text_file(p.string(), text, local, lim, m);
      if (ok) ok = charge(m, text.size());
      if (ok) {
        Converter sub{std::make_shared<const std::string>(p.string()), p.parent_path().string(), local, lim,
                      include_stack, budget};
        ok = parse(text, sub, out, depth);
      }
    }
    include_stack.pop_back();
    diag.append(local);
    if (!ok && !local.has_errors() && !budget.exhausted) diag.error(m, "could not include '" + written + "'");
    return ok;
  }

  bool read_csv(const std::string& path, Node& out, Diagnostics& d, const SourceMark& from) {
    CsvTable t;
    if (!read_csv_table(path, t, d, lim, from)) return false;
    auto f = std::make_shared<const std::string>(path);
    out = Node::list(SourceMark{f, t.lines.empty() ? 1 : t.lines.front(), 1});
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      SourceMark rm{f, t.lines[r], 1};
      if (!charge(rm, 0)) return false;
      Node row = Node::list(rm);
      for (std::size_t c = 0; c < t.rows[r].size(); ++c) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", t.rows[r][c]);
        if (!charge(rm, std::strlen(buf))) return false;
        row.push(Node::scalar(buf, SourceMark{f, t.lines[r], t.cols[r][c]}));
      }
      out.push(std::move(row));
    }
    return true;
  }

  static bool has_document_marker(const std::string& text) {
    for (std::size_t at = 0; at < text.size();) {
      if (text.compare(at, 3, "---") == 0 || text.compare(at, 3, "...") == 0) return true;
      const std::size_t nl = text.find('\n', at);
      if (nl == std::string::npos) break;
      at = nl + 1;
    }
    return false;
  }

  static bool parse(const std::string& text, Converter& c, Node& out, int depth = 0) {
    std::size_t bad = first_non_text(text);
    if (bad != std::string::npos) {
      // Line and column of the offending byte.
      int line = 1, col = 1;
      for (std::size_t i = 0; i < bad; ++i) {
        if (text[i] == '\n') { ++line; col = 1; } else { ++col; }
      }
      c.diag.error(SourceMark{c.file, line, col}, "not a text file: byte " + std::to_string(bad) +
                                                      " is not valid UTF-8 text; expected a YAML document");
      return false;
    }
    try {
      // A second document can only start at a document marker, a line that begins with '---'
      // or '...' (YAML 1.2 c-forbidden: no scalar may contain one). Without such a line the
      // text is one document and is parsed once; parsing it a second time to count documents
      // was half of `plcrt check`'s time on a 10,000-block file.
      RawDoc raw;
      if (!has_document_marker(text)) {
        load_raw(text, raw, c.lim.plain_subset);
        return c.convert(raw, raw.root, out, depth);
      }
      // At most two documents are parsed: YAML::LoadAll keeps going through every document of
      // a mutated file (measured: minutes on the fuzz corpus); two are enough to know that a
      // second one exists, which yaml-cpp's Load would drop without a word.
      std::stringstream in(text);
      YAML::Parser parser(in);
      NullEvents first, second;
      if (!parser.HandleNextDocument(first)) {
        out = Node();
        out.set_mark(SourceMark{c.file, 1, 1});
        return true;
      }
      if (parser.HandleNextDocument(second)) {
        c.diag.error(c.mark(second.start), "a second YAML document starts here; a plcrt file holds exactly one "
                                               "(remove the '---' or '...' line, or split the file)");
        return false;
      }
      load_raw(text, raw, false);
      return c.convert(raw, raw.root, out, depth);
    } catch (const YAML::DeepRecursion& e) {
      c.diag.error(c.mark(e.mark), "nesting too deep for the YAML parser; refusing to read it");
    } catch (const YAML::ParserException& e) {
      c.diag.error(c.mark(e.mark), "YAML syntax error: " + e.msg);
    } catch (const YAML::Exception& e) {
      c.diag.error(c.mark(e.mark), "YAML error: " + e.msg);
    } catch (const std::bad_alloc&) {
      c.diag.error(SourceMark{c.file, 0, 0}, "the YAML text needs more memory than this machine has; refusing to read it");
    } catch (const std::length_error&) {
      c.diag.error(SourceMark{c.file, 0, 0}, "the YAML text expands beyond what can be held in memory; refusing to read it");
    }
    return false;
  }
};

bool start_read(const std::string& text, const std::string& name, Node& out, Diagnostics& diag, const ReadLimits& lim,
                std::vector<std::string>& stack) {
  Budget budget;
  budget.roots = canonical_roots(lim.include_roots.empty() ? default_include_roots(name) : lim.include_roots);
  Converter c{std::make_shared<const std::string>(name), fs::path(name).parent_path().string(), diag, lim, stack, budget};
  if (!c.charge(SourceMark{c.file, 1, 1}, text.size())) return false;
  return Converter::parse(text, c, out);
}

}  // namespace

std::vector<std::string> default_include_roots(const std::string& path) {
  std::vector<std::string> roots;
  fs::path dir = fs::path(path).parent_path();
  roots.push_back(dir.empty() ? std::string(".") : dir.string());
  if (const char* e = std::getenv("PLCRT_INCLUDE_PATH")) {
    std::string s = e;
    std::size_t pos = 0;
    while (pos <= s.size()) {
      std::size_t colon = s.find(':', pos);
      std::string part = s.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos);
      if (!part.empty()) roots.push_back(part);
      if (colon == std::string::npos) break;
      pos = colon + 1;
    }
  }
  return roots;
}

bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, const ReadLimits& lim,
                    const SourceMark& from) {
  auto file = std::make_shared<const std::string>(path);
  SourceMark at = from.known() ? from : SourceMark{file, 0, 0};
  std::error_code ec;
  auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    diag.error(at, "cannot open '" + path + "': no such file");
    return false;
  }
  if (fs::is_directory(st)) {
    diag.error(at, "'" + path + "' is a directory; expected a file");
    return false;
  }
  if (!fs::is_regular_file(st)) {
    diag.error(at, "'" + path + "' is not a regular file");
    return false;
  }
  auto size = fs::file_size(path, ec);
  if (!ec && size > lim.max_file_bytes) {
    diag.error(at, "'" + path + "' is " + std::to_string(size) + " bytes; files larger than " +
                       std::to_string(lim.max_file_bytes) + " bytes are refused");
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    diag.error(at, "cannot open '" + path + "': " + std::strerror(errno));
    return false;
  }
  // Read into a string of the file's size (a stream buffer grown by doubling and then copied was
  // three times the file in memory); whatever the size did not cover (a file that grew, or one
  // whose size is not known) is read after it.
  out.assign(ec ? 0 : static_cast<std::size_t>(size), '\0');
  in.read(out.data(), static_cast<std::streamsize>(out.size()));
  out.resize(static_cast<std::size_t>(in.gcount()));
  if (in) {
    std::ostringstream rest;
    rest << in.rdbuf();
    out += rest.str();
  }
  return true;
}

bool in_plain_subset(const std::string& text) {
  if (first_non_text(text) != std::string::npos || Converter::has_document_marker(text)) return false;
  RawDoc doc;
  RawBuilder b(doc);
  return PlainReader(text, b).read();
}

bool read_yaml_text(const std::string& text, const std::string& name, Node& out, Diagnostics& diag,
                    const ReadLimits& lim) {
  std::vector<std::string> stack;
  return start_read(text, name, out, diag, lim, stack);
}

bool read_yaml_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim) {
  std::string text;
  if (!read_text_file(path, text, diag, lim)) return false;
  std::vector<std::string> stack;
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(fs::absolute(path, ec), ec);
  stack.push_back(ec ? path : canon.string());
  return start_read(text, path, out, diag, lim, stack);
}

bool read_csv_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim,
                   const SourceMark& from) {
  std::string text;
  if (!read_text_file(path, text, diag, lim, from)) return false;
  std::vector<std::string> stack;
  Budget budget;
  Converter c{std::make_shared<const std::string>(path), fs::path(path).parent_path().string(), diag, lim, stack, budget};
  return c.read_csv(path, out, diag, from);
}

bool read_csv_table(const std::string& path, CsvTable& out, Diagnostics& diag, const ReadLimits& lim,
                    const SourceMark& from) {
  std::string text;
  if (!read_text_file(path, text, diag, lim, from)) return false;
  return parse_csv_table(text, path, out, diag);
}

bool parse_csv_table(const std::string& text, const std::string& name, CsvTable& out, Diagnostics& diag) {
  auto file = std::make_shared<const std::string>(name);
  out = CsvTable();
  if (std::size_t bad = first_non_text(text); bad != std::string::npos) {
    int line = 1, col = 1;
    for (std::size_t i = 0; i < bad; ++i) {
      if (text[i] == '\n') { ++line; col = 1; } else { ++col; }
    }
    diag.error(SourceMark{file, line, col}, "not a text file: byte " + std::to_string(bad) +
                                                " is not valid UTF-8 text; expected CSV rows of numbers");
    return false;
  }
  const std::size_t before = diag.error_count();
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t nb = line.find_first_not_of(" \t");
    if (nb == std::string::npos || line[nb] == '#') continue;
    std::vector<std::string> cells;
    std::vector<int> cols;
    std::size_t pos = 0;
    while (true) {
      std::size_t comma = line.find(',', pos);
      std::string cell = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      std::size_t b = cell.find_first_not_of(" \t");
      std::size_t e = cell.find_last_not_of(" \t");
      cols.push_back(static_cast<int>((b == std::string::npos ? 0 : b) + pos) + 1);
      cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    // A cell "reads as a number" when strtod consumes all of it; that includes nan and inf, so
    // a row of them is data (and refused below), never mistaken for a header.
    std::vector<double> vals(cells.size());
    std::vector<bool> reads(cells.size());
    bool any_number = false;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const char* s = cells[i].c_str();
      char* end = nullptr;
      errno = 0;
      vals[i] = cells[i].empty() ? 0.0 : std::strtod(s, &end);
      reads[i] = !cells[i].empty() && end == s + cells[i].size();
      any_number = any_number || reads[i];
    }
    if (first && !any_number) {
      first = false;
      out.header = cells;
      out.header_line = ln;
      continue;
    }
    first = false;
    bool ok = true;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (reads[i] && std::isfinite(vals[i])) continue;
      std::string shown = cells[i].size() > 40 ? cells[i].substr(0, 40) + "..." : cells[i];
      diag.error(SourceMark{file, ln, cols[i]}, "CSV column " + std::to_string(i + 1) + ": found " +
                                                    (cells[i].empty() ? std::string("an empty cell") : "'" + shown + "'") +
                                                    "; expected a finite number");
      ok = false;
      break;
    }
    if (!ok) continue;
    out.rows.push_back(std::move(vals));
    out.lines.push_back(ln);
    out.cols.push_back(std::move(cols));
  }
  if (diag.error_count() != before) return false;
  if (out.rows.empty()) {
    diag.error(SourceMark{file, ln > 0 ? ln : 1, 1}, std::string("no rows of numbers") +
                                                         (out.header.empty() ? "" : " after the header") +
                                                         "; expected CSV rows of numbers separated by commas");
    return false;
  }
  return true;
}

}  // namespace plcrt
