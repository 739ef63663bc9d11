#include "plcrt/diagrams/yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace plcrt {
namespace fs = std::filesystem;

namespace {

// Index of the first byte that is not valid UTF-8 or is a NUL, or npos.
std::size_t first_non_text(const std::string& s) {
  const auto* u = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = u[i];
    if (c == 0) return i;
    if (c < 0x80) { ++i; continue; }
    const std::size_t len = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k)
      if ((u[i + k] & 0xC0) != 0x80) return i;
    i += len;
  }
  return std::string::npos;
}

struct Converter {
  std::shared_ptr<const std::string> file;
  std::string dir;
  Diagnostics& diag;
  const ReadLimits& lim;
  std::vector<std::string>& include_stack;
  std::size_t nodes = 0;
  bool too_many = false;

  SourceMark mark(const YAML::Mark& m) const { return SourceMark{file, m.line + 1, m.column + 1}; }

  bool convert(const YAML::Node& y, Node& out, int depth) {
    if (++nodes > lim.max_nodes) {
      if (!too_many) diag.error(mark(y.Mark()), "document expands to more than " + std::to_string(lim.max_nodes) +
                                                    " nodes (alias expansion?); refusing to read it");
      too_many = true;
      return false;
    }
    if (depth > lim.max_depth) {
      diag.error(mark(y.Mark()), "nesting deeper than " + std::to_string(lim.max_depth) + " levels; refusing to read it");
      return false;
    }
    SourceMark m = mark(y.Mark());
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
          if (!convert(it, c, depth + 1)) { ok = false; if (too_many) return false; continue; }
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
          if (!seen.insert(key).second) {
            const auto* first = out.find_entry(key);
            diag.error(km, "duplicate key '" + key + "'" + (first ? " (first at " + first->key_mark.str() + ")" : std::string()) +
                               "; every key may appear once in a mapping");
            ok = false;
            continue;
          }
          Node c;
          if (!convert(it.second, c, depth + 1)) { ok = false; if (too_many) return false; }
          out.entries().push_back({key, km, std::move(c)});
        }
        return ok;
      }
    }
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
    fs::path canon = fs::weakly_canonical(p, ec);
    std::string key = ec ? p.string() : canon.string();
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
      ok = read_csv_file(p.string(), out, local, lim);
    } else {
      std::string text;
      ok = read_text_file(p.string(), text, local, lim, m);
      if (ok) {
        Converter sub{std::make_shared<const std::string>(p.string()), p.parent_path().string(), local, lim, include_stack};
        ok = parse(text, sub, out, depth);
      }
    }
    include_stack.pop_back();
    diag.append(local);
    if (!ok && !local.has_errors()) diag.error(m, "could not include '" + v.Scalar() + "'");
    return ok;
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
      YAML::Node y = YAML::Load(text);
      return c.convert(y, out, depth);
    } catch (const YAML::DeepRecursion& e) {
      c.diag.error(c.mark(e.mark), "nesting too deep for the YAML parser; refusing to read it");
    } catch (const YAML::ParserException& e) {
      c.diag.error(c.mark(e.mark), "YAML syntax error: " + e.msg);
    } catch (const YAML::Exception& e) {
      c.diag.error(c.mark(e.mark), "YAML error: " + e.msg);
    } catch (const std::exception& e) {
      c.diag.error(SourceMark{c.file, 0, 0}, std::string("could not read YAML: ") + e.what());
    }
    return false;
  }
};

}  // namespace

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
  fs::path p(name);
  Converter c{std::make_shared<const std::string>(name), p.parent_path().string(), diag, lim, stack};
  return Converter::parse(text, c, out);
}

bool read_yaml_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim) {
  std::string text;
  if (!read_text_file(path, text, diag, lim)) return false;
  std::vector<std::string> stack;
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(path, ec);
  stack.push_back(ec ? path : canon.string());
  Converter c{std::make_shared<const std::string>(path), fs::path(path).parent_path().string(), diag, lim, stack};
  return Converter::parse(text, c, out);
}

bool read_csv_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim) {
  std::string text;
  if (!read_text_file(path, text, diag, lim)) return false;
  auto file = std::make_shared<const std::string>(path);
  out = Node::list(SourceMark{file, 1, 1});
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  bool ok = true;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    Node row = Node::list(SourceMark{file, ln, 1});
    std::size_t pos = 0;
    int col = 1;
    bool numeric = true;
    while (true) {
      std::size_t comma = line.find(',', pos);
      std::string cell = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      std::size_t b = cell.find_first_not_of(" \t");
      std::size_t e = cell.find_last_not_of(" \t");
      cell = b == std::string::npos ? std::string() : cell.substr(b, e - b + 1);
      Node n = Node::scalar(cell, SourceMark{file, ln, col});
      double d;
      if (!n.as_double(d)) numeric = false;
      row.push(std::move(n));
      if (comma == std::string::npos) break;
      col += static_cast<int>(comma - pos) + 1;
      pos = comma + 1;
    }
    if (!numeric) {
      if (out.items().empty() && ln == 1) continue;  // a header line
      diag.error(SourceMark{file, ln, 1}, "CSV row " + std::to_string(ln) + ": expected numbers separated by commas");
      ok = false;
      continue;
    }
    out.push(std::move(row));
  }
  return ok;
}

}  // namespace plcrt
