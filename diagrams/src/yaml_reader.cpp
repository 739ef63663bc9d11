#include "plcrt/diagrams/yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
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

  bool convert(const YAML::Node& y, Node& out, int depth) {
    SourceMark m = mark(y.Mark());
    if (!charge(m, y.IsScalar() ? y.Scalar().size() : 0)) return false;
    if (depth > lim.max_depth) {
      diag.error(m, "nesting deeper than " + std::to_string(lim.max_depth) + " levels; refusing to read it");
      return false;
    }
    switch (y.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null:
        out = Node();
        out.set_mark(m);
        return true;
      case YAML::NodeType::Scalar:
        out = Node::scalar(y.Scalar(), m, y.Tag() == "!");
        return true;
      case YAML::NodeType::Sequence: {
        out = Node::list(m);
        bool ok = true;
        for (const auto& it : y) {
          Node c;
          if (!convert(it, c, depth + 1)) { ok = false; if (budget.exhausted) return false; continue; }
          out.push(std::move(c));
        }
        return ok;
      }
      case YAML::NodeType::Map: {
        // `{include: path}` alone splices a file.
        if (y.size() == 1) {
          auto it = y.begin();
          if (it->first.IsScalar() && it->first.Scalar() == "include") {
            return include(it->second, out, depth);
          }
        }
        out = Node::map(m);
        bool ok = true;
        std::set<std::string> seen;
        for (const auto& it : y) {
          SourceMark km = mark(it.first.Mark());
          if (!it.first.IsScalar()) {
            diag.error(km, "mapping keys must be plain text, found a " +
                               std::string(it.first.IsSequence() ? "list" : it.first.IsMap() ? "mapping" : "null"));
            ok = false;
            continue;
          }
          const std::string& key = it.first.Scalar();
          if (!charge(km, key.size())) return false;
          if (!seen.insert(key).second) {
            const auto* first = out.find_entry(key);
            diag.error(km, "duplicate key '" + key + "'" + (first ? " (first at " + first->key_mark.str() + ")" : std::string()) +
                               "; every key may appear once in a mapping");
            ok = false;
            continue;
          }
          Node c;
          if (!convert(it.second, c, depth + 1)) { ok = false; if (budget.exhausted) return false; }
          out.entries().push_back({key, km, std::move(c)});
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

  bool include(const YAML::Node& v, Node& out, int depth) {
    SourceMark m = mark(v.Mark());
    if (!v.IsScalar() || v.Scalar().empty()) {
      diag.error(m, "'include' expects a file path relative to this file");
      return false;
    }
    if (static_cast<int>(include_stack.size()) >= lim.max_include_depth) {
      diag.error(m, "includes nested deeper than " + std::to_string(lim.max_include_depth) + " files");
      return false;
    }
    fs::path p = fs::path(v.Scalar());
    if (p.is_relative()) p = fs::path(dir) / p;
    std::error_code ec;
    fs::path canon = fs::weakly_canonical(fs::absolute(p, ec), ec);
    if (ec) canon = fs::absolute(p).lexically_normal();
    if (!confined(canon, v.Scalar(), m)) return false;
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
        diag.error(m, "include cycle: '" + v.Scalar() + "' is already being read");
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
    if (!ok && !local.has_errors() && !budget.exhausted) diag.error(m, "could not include '" + v.Scalar() + "'");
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
      if (!has_document_marker(text)) return c.convert(YAML::Load(text), out, depth);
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
      return c.convert(YAML::Load(text), out, depth);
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
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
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
