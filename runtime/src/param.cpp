#include "plcrt/runtime/param.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <unordered_set>

#include "plcrt/runtime/units.hpp"

namespace plcrt {

const char* param_kind_name(ParamKind k) {
  switch (k) {
    case ParamKind::Real: return "number";
    case ParamKind::Int: return "integer";
    case ParamKind::Bool: return "boolean";
    case ParamKind::String: return "string";
    case ParamKind::Enum: return "choice";
    case ParamKind::Vector: return "vector";
    case ParamKind::Matrix: return "matrix";
    case ParamKind::Tree: return "table";
  }
  return "?";
}

static ParamSpec make(std::string name, ParamKind k, std::string unit, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.kind = k;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}
ParamSpec real_param(std::string n, std::string u, std::string d) { return make(std::move(n), ParamKind::Real, std::move(u), std::move(d)); }
ParamSpec int_param(std::string n, std::string d) { return make(std::move(n), ParamKind::Int, "1", std::move(d)); }
ParamSpec bool_param(std::string n, std::string d) { return make(std::move(n), ParamKind::Bool, "1", std::move(d)); }
ParamSpec string_param(std::string n, std::string d) { return make(std::move(n), ParamKind::String, "1", std::move(d)); }
ParamSpec enum_param(std::string n, std::vector<std::string> c, std::string d) {
  auto s = make(std::move(n), ParamKind::Enum, "1", std::move(d));
  s.choices = std::move(c);
  return s;
}
ParamSpec vector_param(std::string n, std::string u, std::string d) { return make(std::move(n), ParamKind::Vector, std::move(u), std::move(d)); }
ParamSpec matrix_param(std::string n, std::string u, std::string d) { return make(std::move(n), ParamKind::Matrix, std::move(u), std::move(d)); }
ParamSpec tree_param(std::string n, std::string d) { return make(std::move(n), ParamKind::Tree, "1", std::move(d)); }

static std::string fmt_num(double v) {
  // Shortest form that round-trips, fixed or scientific whichever is shorter (20, not 2e+01;
  // 1e-10, not 0.0000000001): std::to_chars without a format (C++17 [charconv.to.chars]).
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string ParamValue::str() const {
  std::ostringstream os;
  switch (kind) {
    case ParamKind::Real: return fmt_num(real);
    case ParamKind::Int: return std::to_string(integer);
    case ParamKind::Bool: return boolean ? "true" : "false";
    case ParamKind::String:
    case ParamKind::Enum: return text();
    case ParamKind::Vector:
      os << "[";
      for (std::size_t i = 0; i < vec().size(); ++i) os << (i ? ", " : "") << fmt_num(vec()[i]);
      os << "]";
      return os.str();
    case ParamKind::Matrix:
      os << "[";
      for (int r = 0; r < mat().rows; ++r) {
        os << (r ? ", " : "") << "[";
        for (int c = 0; c < mat().cols; ++c) os << (c ? ", " : "") << fmt_num(mat()(r, c));
        os << "]";
      }
      os << "]";
      return os.str();
    case ParamKind::Tree: return "{...}";
  }
  return "";
}

ParamName::ParamName(const std::string& s) {
  // A node-based set: the strings never move once inserted.
  static std::mutex m;
  static std::unordered_set<std::string> names;
  std::lock_guard<std::mutex> lock(m);
  p_ = &*names.insert(s).first;
}

namespace {
auto by_name(const ParamSet::Values& v, const std::string& name) {
  return std::lower_bound(v.begin(), v.end(), name, [](const auto& e, const std::string& n) { return e.first.str() < n; });
}
}  // namespace

const ParamValue* ParamSet::find(const std::string& name) const {
  auto it = by_name(values_, name);
  return it != values_.end() && it->first.str() == name ? &it->second : nullptr;
}

void ParamSet::put(const std::string& name, ParamValue v) {
  auto it = values_.begin() + (by_name(values_, name) - values_.cbegin());
  if (it != values_.end() && it->first.str() == name) it->second = std::move(v);
  else values_.emplace(it, ParamName(name), std::move(v));
}

const ParamValue& ParamSet::get(const std::string& name) const {
  if (const ParamValue* v = find(name)) return *v;
  static const ParamValue empty;
  return empty;
}

namespace {

// A tiny reader for default values written in diagram flow syntax: scalars, [lists], {} .
// Defaults are written by block authors, so this only needs what they use.
struct FlowReader {
  const std::string& s;
  std::size_t i = 0;
  SourceMark mark;
  bool ok = true;
  int map_depth = 0;
  void ws() { while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i; }
  Node value() {
    ws();
    if (i < s.size() && s[i] == '[') {
      ++i;
      Node l = Node::list(mark);
      ws();
      if (i < s.size() && s[i] == ']') { ++i; return l; }
      while (ok) {
        l.push(value());
        ws();
        if (i < s.size() && s[i] == ',') { ++i; continue; }
        if (i < s.size() && s[i] == ']') { ++i; break; }
        ok = false;
      }
      return l;
    }
    if (i < s.size() && s[i] == '{') {
      // A flow mapping {key: value, ...} (YAML flow style), so a structured parameter can be
      // given as an example or with --set like any other.
      ++i;
      Node m = Node::map(mark);
      ws();
      if (i < s.size() && s[i] == '}') { ++i; return m; }
      ++map_depth;
      while (ok) {
        ws();
        const std::size_t kb = i;
        while (i < s.size() && s[i] != ':' && s[i] != ',' && s[i] != '}' && s[i] != '[' && s[i] != '{') ++i;
        std::string key = s.substr(kb, i - kb);
        while (!key.empty() && key.back() == ' ') key.pop_back();
        if (key.empty() || i >= s.size() || s[i] != ':' || m.find(key)) { ok = false; break; }
        ++i;
        m.set(key, mark, value());
        ws();
        if (i < s.size() && s[i] == ',') { ++i; continue; }
        if (i < s.size() && s[i] == '}') { ++i; break; }
        ok = false;
      }
      --map_depth;
      return m;
    }
    std::size_t b = i;
    while (i < s.size() && s[i] != ',' && s[i] != ']' && !(map_depth > 0 && s[i] == '}')) ++i;
    std::string t = s.substr(b, i - b);
    while (!t.empty() && t.back() == ' ') t.pop_back();
    if (t == "~" || t == "null") return Node();
    bool quoted = t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front();
    if (quoted) t = t.substr(1, t.size() - 2);
    return Node::scalar(t, mark, quoted);
  }
};

bool read_real(const ParamSpec& spec, const Node& n, double& v, Diagnostics& diag, const std::string& what) {
  if (!n.is_scalar()) {
    diag.error(n.mark(), "parameter '" + spec.name + "': expected " + what + ", found a " + n.kind_name());
    return false;
  }
  std::string err;
  if (!parse_quantity(n.text(), spec.unit, v, err)) {
    diag.error(n.mark(), "parameter '" + spec.name + "': " + err);
    return false;
  }
  return true;
}

bool check_bounds(const ParamSpec& spec, double v, const SourceMark& m, Diagnostics& diag) {
  if (spec.min && (spec.min_exclusive ? !(v > *spec.min) : !(v >= *spec.min))) {
    diag.error(m, "parameter '" + spec.name + "': " + fmt_num(v) + " is out of range; expected " +
                      (spec.min_exclusive ? "> " : ">= ") + fmt_num(*spec.min) +
                      (spec.unit == "1" ? "" : " " + spec.unit));
    return false;
  }
  if (spec.max && !(v <= *spec.max)) {
    diag.error(m, "parameter '" + spec.name + "': " + fmt_num(v) + " is out of range; expected <= " +
                      fmt_num(*spec.max) + (spec.unit == "1" ? "" : " " + spec.unit));
    return false;
  }
  return true;
}

}  // namespace

bool parse_flow(const std::string& text, const SourceMark& mark, Node& out) {
  FlowReader r{text, 0, mark};
  out = r.value();
  r.ws();
  return r.ok && r.i == text.size();
}

bool convert_param(const ParamSpec& spec, const Node& n, ParamValue& out, Diagnostics& diag) {
  out = ParamValue();
  out.kind = spec.kind;
  out.mark = n.mark();
  const std::size_t before = diag.error_count();
  switch (spec.kind) {
    case ParamKind::Real:
      if (read_real(spec, n, out.real, diag, "a number" + std::string(spec.unit == "1" ? "" : " in " + spec.unit)))
        check_bounds(spec, out.real, n.mark(), diag);
      break;
    case ParamKind::Int:
      if (!n.as_int(out.integer)) {
        // A string of digits too long for an integer is a size beyond the limit, not a type error.
        const std::string& t = n.is_scalar() ? n.text() : std::string();
        const bool digits = !t.empty() && t.find_first_not_of("0123456789", t[0] == '-' || t[0] == '+' ? 1 : 0) == std::string::npos &&
                            t.size() > (t[0] == '-' || t[0] == '+' ? 1u : 0u);
        if (digits)
          diag.error(n.mark(), "parameter '" + spec.name + "': " + t + " is too large; expected at most " +
                                   (spec.max ? std::to_string(static_cast<long long>(*spec.max)) : std::string("10000000")));
        else
          diag.error(n.mark(), "parameter '" + spec.name + "': expected an integer, found " +
                                   (n.is_scalar() ? "'" + n.text() + "'" : std::string("a ") + n.kind_name()));
      } else if (!spec.max && (out.integer > 10'000'000 || out.integer < -10'000'000)) {
        // Integers size memory (widths, counts, resolutions): an absurd one is an error here,
        // not an allocation failure later.
        diag.error(n.mark(), "parameter '" + spec.name + "': " + n.text() + " is too large; expected at most 10000000");
      } else {
        check_bounds(spec, static_cast<double>(out.integer), n.mark(), diag);
      }
      break;
    case ParamKind::Bool:
      if (!n.as_bool(out.boolean))
        diag.error(n.mark(), "parameter '" + spec.name + "': expected true or false, found " +
                                 (n.is_scalar() ? "'" + n.text() + "'" : std::string("a ") + n.kind_name()));
      break;
    case ParamKind::String:
      if (!n.is_scalar()) diag.error(n.mark(), "parameter '" + spec.name + "': expected a string, found a " + n.kind_name());
      else out.payload = n.text();
      break;
    case ParamKind::Enum:
      if (!n.is_scalar()) {
        diag.error(n.mark(), "parameter '" + spec.name + "': expected one of " + quoted_list(spec.choices) + ", found a " + n.kind_name());
      } else {
        bool found = false;
        for (const auto& c : spec.choices) found = found || c == n.text();
        if (!found) {
          std::string sug = closest_match(n.text(), spec.choices);
          diag.error(n.mark(), "parameter '" + spec.name + "': unknown choice '" + n.text() + "'; expected " +
                                   quoted_list(spec.choices) + (sug.empty() ? "" : " (did you mean '" + sug + "'?)"));
        }
        out.payload = n.text();
      }
      break;
    case ParamKind::Vector:
      if (n.is_scalar()) {
        double v;
        if (read_real(spec, n, v, diag, "a number or a list of numbers") && check_bounds(spec, v, n.mark(), diag)) out.payload = std::vector<double>{v};
      } else if (n.is_list()) {
        out.vec_mut().reserve(n.items().size());
        for (const auto& it : n.items()) {
          double v;
          if (read_real(spec, it, v, diag, "a number") && check_bounds(spec, v, it.mark(), diag)) out.vec_mut().push_back(v);
        }
      } else {
        diag.error(n.mark(), "parameter '" + spec.name + "': expected a list of numbers, found a " + n.kind_name());
      }
      break;
    case ParamKind::Matrix: {
      auto row_of = [&](const Node& r, std::vector<double>& row) {
        if (r.is_scalar()) {
          double v;
          if (read_real(spec, r, v, diag, "a number")) row.push_back(v);
          return;
        }
        if (!r.is_list()) {
          diag.error(r.mark(), "parameter '" + spec.name + "': expected a matrix row (a list of numbers), found a " + r.kind_name());
          return;
        }
        for (const auto& it : r.items()) {
          double v;
          if (read_real(spec, it, v, diag, "a number")) row.push_back(v);
        }
      };
      if (n.is_scalar()) {
        // A number is a 1x1 matrix: read in place, without the rows a list needs.
        double v;
        if (read_real(spec, n, v, diag, "a number")) out.payload = Matrix{1, 1, {v}};
        break;
      }
      std::vector<std::vector<double>> rows;
      if (n.is_list()) {
        bool nested = !n.items().empty() && n.items()[0].is_list();
        if (!nested) {
          rows.emplace_back();
          row_of(n, rows.back());
        } else {
          for (const auto& r : n.items()) {
            rows.emplace_back();
            row_of(r, rows.back());
          }
        }
      } else {
        diag.error(n.mark(), "parameter '" + spec.name + "': expected a matrix (a list of rows), found a " + n.kind_name());
      }
      if (diag.error_count() == before && !rows.empty()) {
        Matrix& m = out.mat_mut();
        m.rows = static_cast<int>(rows.size());
        m.cols = static_cast<int>(rows[0].size());
        for (std::size_t r = 0; r < rows.size(); ++r) {
          if (rows[r].size() != rows[0].size()) {
            diag.error(n.is_list() && r < n.items().size() ? n.items()[r].mark() : n.mark(),
                       "parameter '" + spec.name + "': row " + std::to_string(r + 1) + " has " +
                           std::to_string(rows[r].size()) + " elements; expected " +
                           std::to_string(rows[0].size()) + " like row 1");
            break;
          }
          m.data.insert(m.data.end(), rows[r].begin(), rows[r].end());
        }
      }
      break;
    }
    case ParamKind::Tree:
      out.payload = std::make_shared<const Node>(n);
      break;
  }
  return diag.error_count() == before;
}

const ParamValue* ParamDefaults::get(const ParamSpec& spec) {
  auto [it, fresh] = cache_.try_emplace(&spec);
  if (fresh && spec.default_text && spec.kind != ParamKind::Tree) {
    Node n;
    Diagnostics d;
    ParamValue v;
    if (parse_flow(*spec.default_text, SourceMark{}, n) && convert_param(spec, n, v, d)) {
      v.mark = SourceMark{};
      it->second = std::move(v);
    }
  }
  return it->second ? &*it->second : nullptr;
}

bool build_params(const std::vector<ParamSpec>& specs, const std::vector<Node::Entry>& given,
                  const SourceMark& block_mark, const std::string& where, ParamSet& out, Diagnostics& diag,
                  ParamDefaults* defaults) {
  const std::size_t before = diag.error_count();
  out.reserve(specs.size());
  for (const auto& g : given) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs) if (s.name == g.key) spec = &s;
    if (!spec) {
      std::vector<std::string> names;  // for the message only
      for (const auto& s : specs) names.push_back(s.name);
      std::string sug = closest_match(g.key, names);
      diag.error(g.key_mark, "unknown parameter '" + g.key + "' for " + where +
                                 (sug.empty() ? "" : "; did you mean '" + sug + "'?") + " (parameters: " +
                                 (names.empty() ? std::string("none") : quoted_list(names, " and ")) + ")");
      continue;
    }
    ParamValue v;
    if (convert_param(*spec, g.value, v, diag)) out.put(spec->name, std::move(v));
  }
  // The parameters in the unit of the block's signal must agree: `initial: 0.1 m` with
  // `final: 6 bar` is a mistake, not a step (and so is [300 mm, 6 bar] in one vector).
  {
    std::string first_unit, first_text;
    for (const auto& g : given) {
      const ParamSpec* spec = nullptr;
      for (const auto& s : specs) if (s.name == g.key) spec = &s;
      if (!spec || spec->unit != kSignalUnit || !out.has(g.key)) continue;
      const std::vector<Node> single{g.value};
      for (const auto& it : g.value.is_list() ? g.value.items() : single) {
        if (!it.is_scalar()) continue;
        const std::string u = quantity_si_unit(it.text());
        if (u.empty()) continue;
        if (first_unit.empty()) {
          first_unit = u;
          first_text = g.key + ": " + it.text();
        } else if (u != first_unit) {
          diag.error(it.mark(), "parameter '" + g.key + "' of " + where + ": '" + it.text() + "' is in " + u + " but '" + first_text +
                                    "' is in " + first_unit + "; the values of one signal share one unit");
        }
      }
    }
  }
  for (const auto& s : specs) {
    bool present = false;
    for (const auto& g : given) present = present || g.key == s.name;
    if (present) continue;
    if (!s.default_text) {
      diag.error(block_mark, "missing parameter '" + s.name + "' (" + param_kind_name(s.kind) +
                                 (s.unit == "1" ? "" : " in " + s.unit) + ") for " + where + ": " + s.doc);
      continue;
    }
    if (const ParamValue* cached = defaults ? defaults->get(s) : nullptr) {
      ParamValue v = *cached;
      v.mark = block_mark;
      out.put(s.name, std::move(v));
      continue;
    }
    Node n;
    Diagnostics d2;
    ParamValue v;
    if (!parse_flow(*s.default_text, block_mark, n) || !convert_param(s, n, v, d2)) {
      diag.error(block_mark, "internal: default of parameter '" + s.name + "' of " + where + " ('" +
                                 *s.default_text + "') does not convert: " + d2.str());
      continue;
    }
    v.mark = block_mark;
    out.put(s.name, std::move(v));
  }
  return diag.error_count() == before;
}

}  // namespace plcrt
