// .fis / .fll / data-tree readers and the .fis writer. Hand-written line parsers rather than
// fuzzylite's FisImporter/FllImporter: those throw on the first problem without a line number,
// and accept constructs (hedges, nested rules, per-output operators) a MATLAB FIS cannot hold.
// fuzzylite's importer is used in the tests as an oracle on the files we accept.
#include "plcrt/blocks/fuzzy/fis_io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

namespace plcrt::fuzzy {

namespace {

SourceMark at(const std::shared_ptr<const std::string>& file, int line, int col = 1) {
  SourceMark m;
  m.file = file;
  m.line = line;
  m.col = col;
  return m;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool parse_number(const std::string& s, double& v) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(v);
}

bool parse_int(const std::string& s, int& v) {
  double d = 0;
  if (!parse_number(s, d) || d != std::floor(d) || std::abs(d) > 1e6) return false;
  v = static_cast<int>(d);
  return true;
}

// A declared count (NumInputs, NumOutputs, NumRules, NumMFs): 0 on success, else what is wrong
// with it. A count above the cap is said to be so, not called a non-integer: 1000000000 is an
// integer, only one no rule base plcrt reads can have.
constexpr int kMaxCount = 1000000;
std::string count_error(const std::string& s, int& v) {
  double d = 0;
  if (!parse_number(s, d) || d != std::floor(d) || d < 0) return "expected a non-negative integer";
  if (d > kMaxCount) return "above the limit of " + std::to_string(kMaxCount) + " a count may have";
  v = static_cast<int>(d);
  return {};
}

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream is(s);
  std::vector<std::string> v;
  std::string w;
  while (is >> w) v.push_back(w);
  return v;
}

std::string fmt(double v) {
  char b[64];
  auto r = std::to_chars(b, b + sizeof b, v);  // shortest form that reads back exactly
  return std::string(b, r.ptr);
}

// The text before a '%' comment outside single quotes (MATLAB's comment character; files carry
// comments after MF parameters too, and names may hold a '%').
std::string strip_comment(const std::string& s) {
  bool quoted = false;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k] == '\'') quoted = !quoted;
    else if (s[k] == '%' && !quoted) return s.substr(0, k);
  }
  return s;
}

std::string unquote(const std::string& s) {
  const std::string t = trim(s);
  if (t.size() >= 2 && t.front() == '\'' && t.back() == '\'') return t.substr(1, t.size() - 2);
  return t;
}

template <class E>
struct Choice {
  const char* name;
  E value;
};

template <class E, std::size_t N>
bool pick(const std::string& word, const Choice<E> (&choices)[N], E& out, const SourceMark& m, const std::string& what,
          Diagnostics& d) {
  std::vector<std::string> names;
  for (const auto& c : choices) {
    if (word == c.name) {
      out = c.value;
      return true;
    }
    names.emplace_back(c.name);
  }
  std::string msg = "unknown " + what + " '" + word + "'; expected " + quoted_list(names);
  const std::string near = closest_match(word, names);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  d.error(m, msg);
  return false;
}

constexpr Choice<FisType> kTypes[] = {{"mamdani", FisType::Mamdani}, {"sugeno", FisType::Sugeno}};
constexpr Choice<AndMethod> kAnd[] = {{"min", AndMethod::Min}, {"prod", AndMethod::Prod}};
constexpr Choice<OrMethod> kOr[] = {{"max", OrMethod::Max}, {"probor", OrMethod::Probor}};
constexpr Choice<ImpMethod> kImp[] = {{"min", ImpMethod::Min}, {"prod", ImpMethod::Prod}};
constexpr Choice<AggMethod> kAgg[] = {{"max", AggMethod::Max}, {"sum", AggMethod::Sum}, {"probor", AggMethod::Probor}};
constexpr Choice<Defuzz> kDefuzz[] = {{"centroid", Defuzz::Centroid}, {"bisector", Defuzz::Bisector},
                                      {"mom", Defuzz::Mom},           {"som", Defuzz::Som},
                                      {"lom", Defuzz::Lom},           {"wtaver", Defuzz::Wtaver},
                                      {"wtsum", Defuzz::Wtsum}};

bool parse_mf_name(const std::string& word, MfType& t, const SourceMark& m, Diagnostics& d) {
  if (mf_from_name(word, t)) return true;
  const auto names = mf_names();
  std::string msg = "unknown membership function '" + word + "'; expected one of " + quoted_list(names);
  const std::string near = closest_match(word, names);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  d.error(m, msg);
  return false;
}

// "[a b c]" (spaces or commas) -> numbers.
bool parse_vector(const std::string& s, std::vector<double>& v, const SourceMark& m, const std::string& what,
                  Diagnostics& d) {
  std::string t = trim(s);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') {
    d.error(m, what + ": found '" + t + "'; expected a bracketed list of numbers like [0 1]");
    return false;
  }
  t = t.substr(1, t.size() - 2);
  std::replace(t.begin(), t.end(), ',', ' ');
  v.clear();
  for (const auto& w : split_ws(t)) {
    double x = 0;
    if (!parse_number(w, x)) {
      d.error(m, what + ": '" + w + "' is not a finite number");
      return false;
    }
    v.push_back(x);
  }
  return true;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Rule text

bool parse_rule_text(const std::string& text, const FisSpec& fis, const SourceMark& mark, Rule& r, Diagnostics& d) {
  r = Rule{};
  r.mark = mark;
  r.ante.assign(fis.inputs.size(), 0);
  r.cons.assign(fis.outputs.size(), 0);
  const auto w = split_ws(text);
  const std::size_t before = d.error_count();
  auto fail = [&](const std::string& msg) {
    d.error(mark, "rule '" + text + "': " + msg);
    return false;
  };
  std::size_t i = 0;
  if (w.empty() || w[0] != "if") return fail("expected it to start with 'if'");
  ++i;
  auto find_var = [](const std::vector<Variable>& vs, const std::string& n) {
    for (std::size_t k = 0; k < vs.size(); ++k)
      if (vs[k].name == n) return static_cast<int>(k);
    return -1;
  };
  auto var_names = [](const std::vector<Variable>& vs) {
    std::vector<std::string> n;
    for (const auto& v : vs) n.push_back(v.name);
    return n;
  };
  int conn = 0;  // 0 unknown, 1 and, 2 or
  for (;;) {
    if (i + 2 >= w.size()) return fail("incomplete clause; expected '<input> is [not] <term>'");
    const std::string var = w[i];
    if (w[i + 1] != "is") return fail("found '" + w[i + 1] + "' after '" + var + "'; expected 'is'");
    i += 2;
    bool neg = false;
    if (w[i] == "not") {
      neg = true;
      ++i;
      if (i >= w.size()) return fail("expected a term after 'not'");
    }
    const std::string term = w[i++];
    const int vi = find_var(fis.inputs, var);
    if (vi < 0) {
      fail("unknown input '" + var + "'; expected " + quoted_list(var_names(fis.inputs)));
    } else {
      const auto& v = fis.inputs[static_cast<std::size_t>(vi)];
      const int ti = v.find_term(term);
      std::vector<std::string> tn;
      for (const auto& t : v.terms) tn.push_back(t.name);
      if (ti < 0) fail("input '" + var + "' has no term '" + term + "'; expected " + quoted_list(tn));
      else if (r.ante[static_cast<std::size_t>(vi)] != 0) fail("input '" + var + "' appears twice");
      else r.ante[static_cast<std::size_t>(vi)] = neg ? -(ti + 1) : ti + 1;
    }
    if (i >= w.size()) return fail("expected 'then'");
    if (w[i] == "then") break;
    const int c = w[i] == "and" ? 1 : w[i] == "or" ? 2 : 0;
    if (c == 0) return fail("found '" + w[i] + "'; expected 'and', 'or' or 'then'");
    if (conn != 0 && c != conn) return fail("mixes 'and' and 'or'; a MATLAB rule has one connective");
    conn = c;
    ++i;
  }
  r.use_or = conn == 2;
  ++i;  // then
  for (;;) {
    if (i + 3 > w.size()) return fail("incomplete consequent; expected '<output> is <term>'");
    const std::string var = w[i];
    if (w[i + 1] != "is") return fail("found '" + w[i + 1] + "' after '" + var + "'; expected 'is'");
    bool neg = false;
    if (w[i + 2] == "not") {  // a NOT consequent (MATLAB: negative index; fuzzylite: the 'not' hedge)
      neg = true;
      ++i;
      if (i + 2 >= w.size()) return fail("expected a term after 'not'");
    }
    const std::string term = w[i + 2];
    i += 3;
    const int vi = find_var(fis.outputs, var);
    if (vi < 0) {
      fail("unknown output '" + var + "'; expected " + quoted_list(var_names(fis.outputs)));
    } else {
      const auto& v = fis.outputs[static_cast<std::size_t>(vi)];
      const int ti = v.find_term(term);
      std::vector<std::string> tn;
      for (const auto& t : v.terms) tn.push_back(t.name);
      if (ti < 0) fail("output '" + var + "' has no term '" + term + "'; expected " + quoted_list(tn));
      else r.cons[static_cast<std::size_t>(vi)] = neg ? -(ti + 1) : ti + 1;
    }
    if (i >= w.size()) break;
    if (w[i] == "and") {
      ++i;
      continue;
    }
    if (w[i] == "with") {
      if (i + 2 != w.size() || !parse_number(w[i + 1], r.weight))
        return fail("expected one number after 'with' at the end of the rule");
      break;
    }
    return fail("found '" + w[i] + "'; expected 'and', 'with <weight>' or the end of the rule");
  }
  return d.error_count() == before;
}

std::string rule_text(const Rule& r, const FisSpec& fis) {
  std::string s = "if";
  bool first = true;
  for (std::size_t i = 0; i < r.ante.size(); ++i) {
    const int k = r.ante[i];
    if (k == 0) continue;
    if (!first) s += r.use_or ? " or" : " and";
    first = false;
    s += " " + fis.inputs[i].name + " is " + (k < 0 ? "not " : "") + fis.inputs[i].terms[static_cast<std::size_t>(std::abs(k) - 1)].name;
  }
  s += " then";
  first = true;
  for (std::size_t o = 0; o < r.cons.size(); ++o) {
    const int k = r.cons[o];
    if (k == 0) continue;
    if (!first) s += " and";
    first = false;
    s += " " + fis.outputs[o].name + " is " + (k < 0 ? "not " : "") +
         fis.outputs[o].terms[static_cast<std::size_t>(std::abs(k) - 1)].name;
  }
  if (r.weight != 1.0) s += " with " + fmt(r.weight);
  return s;
}

// ------------------------------------------------------------------------------------------------
// MATLAB .fis

bool read_fis_text(const std::string& text_in, const std::string& file_name, FisSpec& fis, Diagnostics& d) {
  fis = FisSpec{};
  const auto file = std::make_shared<const std::string>(file_name);
  fis.mark = at(file, 1);
  const std::size_t before = d.error_count();
  // A UTF-8 byte-order mark (editors on Windows write one; MATLAB reads past it).
  const bool bom = text_in.size() >= 3 && text_in.compare(0, 3, "\xEF\xBB\xBF") == 0;
  std::istringstream is(bom ? text_in.substr(3) : text_in);
  std::string line;
  int ln = 0;
  enum class Sec { None, System, Input, Output, Rules } sec = Sec::None;
  Variable* var = nullptr;
  int declared_in = -1, declared_out = -1, declared_rules = -1;
  std::vector<int> declared_mfs_in, declared_mfs_out;
  std::vector<std::pair<std::string, SourceMark>> rule_lines;
  bool seen_system = false, have_defuzz = false;
  std::string type_text = "mamdani";
  SourceMark type_mark = fis.mark;
  std::vector<std::pair<std::string, SourceMark>> methods[5];  // and, or, imp, agg, defuzz
  while (std::getline(is, line)) {
    ++ln;
    std::string t = trim(strip_comment(line));
    if (t.empty() || t[0] == '#') continue;
    const SourceMark m = at(file, ln, static_cast<int>(line.find_first_not_of(" \t")) + 1 + (ln == 1 && bom ? 3 : 0));
    if (t.front() == '[') {
      if (t.back() != ']') {
        d.error(m, "section header '" + t + "' is not closed; expected [System], [InputN], [OutputN] or [Rules]");
        sec = Sec::None;
        continue;
      }
      const std::string s = t.substr(1, t.size() - 2);
      var = nullptr;
      auto index_of = [&](const std::string& prefix, std::vector<Variable>& vs, std::vector<int>& nmf) {
        int k = 0;
        if (!parse_int(s.substr(prefix.size()), k) || k != static_cast<int>(vs.size()) + 1) {
          d.error(m, "section [" + s + "] out of order; expected [" + prefix + std::to_string(vs.size() + 1) + "]");
          return false;
        }
        vs.emplace_back();
        vs.back().mark = m;
        nmf.push_back(-1);
        var = &vs.back();
        return true;
      };
      if (s == "System") sec = Sec::System, seen_system = true;
      else if (s == "Rules") sec = Sec::Rules;
      else if (s.rfind("Input", 0) == 0) sec = index_of("Input", fis.inputs, declared_mfs_in) ? Sec::Input : Sec::None;
      else if (s.rfind("Output", 0) == 0) sec = index_of("Output", fis.outputs, declared_mfs_out) ? Sec::Output : Sec::None;
      else {
        d.error(m, "unknown section [" + s + "]; expected [System], [InputN], [OutputN] or [Rules]");
        sec = Sec::None;
      }
      continue;
    }
    if (sec == Sec::Rules) {
      rule_lines.emplace_back(t, m);
      continue;
    }
    const auto eq = t.find('=');
    if (eq == std::string::npos) {
      d.error(m, "found '" + t + "'; expected Key=Value");
      continue;
    }
    const std::string key = trim(t.substr(0, eq)), val = trim(t.substr(eq + 1));
    if (sec == Sec::System) {
      if (key == "Name") fis.name = unquote(val);
      else if (key == "Type") type_text = unquote(val), type_mark = m;
      else if (key == "Version") {
      } else if (key == "NumInputs" || key == "NumOutputs" || key == "NumRules") {
        int n = -1;  // a count that cannot be read is not compared with what the file holds
        if (const std::string why = count_error(val, n); !why.empty()) d.error(m, key + " = '" + val + "': " + why);
        (key == "NumInputs" ? declared_in : key == "NumOutputs" ? declared_out : declared_rules) = n;
      } else if (key == "AndMethod") methods[0].emplace_back(unquote(val), m);
      else if (key == "OrMethod") methods[1].emplace_back(unquote(val), m);
      else if (key == "ImpMethod") methods[2].emplace_back(unquote(val), m);
      else if (key == "AggMethod") methods[3].emplace_back(unquote(val), m);
      else if (key == "DefuzzMethod") methods[4].emplace_back(unquote(val), m), have_defuzz = true;
      else if (key == "DisableStructuralChecks") {
        // Newer MATLAB writes it (a flag of its fis objects, 0 or 1); it does not change evaluation.
        if (val != "0" && val != "1") d.error(m, "DisableStructuralChecks = '" + val + "'; expected 0 or 1");
      } else
        d.error(m, "unknown [System] key '" + key + "'; expected Name, Type, Version, NumInputs, NumOutputs, "
                   "NumRules, AndMethod, OrMethod, ImpMethod, AggMethod, DefuzzMethod or DisableStructuralChecks");
    } else if ((sec == Sec::Input || sec == Sec::Output) && var) {
      auto& nmf = sec == Sec::Input ? declared_mfs_in.back() : declared_mfs_out.back();
      if (key == "Name") var->name = unquote(val);
      else if (key == "Range") {
        std::vector<double> r;
        if (parse_vector(val, r, m, "Range", d)) {
          if (r.size() != 2) d.error(m, "Range has " + std::to_string(r.size()) + " numbers; expected [lo hi]");
          else var->lo = r[0], var->hi = r[1];
        }
      } else if (key == "NumMFs") {
        nmf = -1;
        if (const std::string why = count_error(val, nmf); !why.empty()) d.error(m, "NumMFs = '" + val + "': " + why);
      } else if (key.rfind("MF", 0) == 0) {
        int k = 0;
        if (!parse_int(key.substr(2), k) || k != static_cast<int>(var->terms.size()) + 1) {
          d.error(m, "'" + key + "' out of order; expected MF" + std::to_string(var->terms.size() + 1));
          continue;
        }
        // 'name':'type',[params]
        Term term;
        term.mark = m;
        const auto c1 = val.find("':'");
        const auto comma = val.find(',', c1 == std::string::npos ? 0 : c1);
        if (val.empty() || val[0] != '\'' || c1 == std::string::npos || comma == std::string::npos) {
          d.error(m, "membership function '" + val + "'; expected 'name':'type',[params]");
          continue;
        }
        term.name = val.substr(1, c1 - 1);
        const std::string type = unquote(val.substr(c1 + 2, comma - c1 - 2));
        if (!parse_mf_name(type, term.type, m, d)) continue;
        if (!parse_vector(val.substr(comma + 1), term.params, m, "parameters of '" + term.name + "'", d)) continue;
        var->terms.push_back(std::move(term));
      } else {
        d.error(m, "unknown key '" + key + "' in a variable section; expected Name, Range, NumMFs or MFn");
      }
    } else {
      d.error(m, "'" + key + "' outside a section; expected it under [System], [InputN] or [OutputN]");
    }
  }
  if (!seen_system) d.error(fis.mark, "no [System] section; expected a MATLAB .fis file");
  pick(type_text, kTypes, fis.type, type_mark, "system type", d);
  fis.defuzz = fis.type == FisType::Sugeno ? Defuzz::Wtaver : Defuzz::Centroid;
  for (auto& [v, m] : methods[0]) pick(v, kAnd, fis.and_method, m, "AndMethod", d);
  for (auto& [v, m] : methods[1]) pick(v, kOr, fis.or_method, m, "OrMethod", d);
  for (auto& [v, m] : methods[2]) pick(v, kImp, fis.imp_method, m, "ImpMethod", d);
  for (auto& [v, m] : methods[3]) pick(v, kAgg, fis.agg_method, m, "AggMethod", d);
  for (auto& [v, m] : methods[4]) pick(v, kDefuzz, fis.defuzz, m, "DefuzzMethod", d);
  (void)have_defuzz;
  if (declared_in >= 0 && declared_in != static_cast<int>(fis.inputs.size()))
    d.error(fis.mark, "NumInputs=" + std::to_string(declared_in) + " but " + std::to_string(fis.inputs.size()) + " [Input] sections found");
  if (declared_out >= 0 && declared_out != static_cast<int>(fis.outputs.size()))
    d.error(fis.mark, "NumOutputs=" + std::to_string(declared_out) + " but " + std::to_string(fis.outputs.size()) + " [Output] sections found");
  for (std::size_t i = 0; i < fis.inputs.size(); ++i)
    if (declared_mfs_in[i] >= 0 && declared_mfs_in[i] != static_cast<int>(fis.inputs[i].terms.size()))
      d.error(fis.inputs[i].mark, "[Input" + std::to_string(i + 1) + "] NumMFs=" + std::to_string(declared_mfs_in[i]) +
                                      " but " + std::to_string(fis.inputs[i].terms.size()) + " MF lines found");
  for (std::size_t i = 0; i < fis.outputs.size(); ++i)
    if (declared_mfs_out[i] >= 0 && declared_mfs_out[i] != static_cast<int>(fis.outputs[i].terms.size()))
      d.error(fis.outputs[i].mark, "[Output" + std::to_string(i + 1) + "] NumMFs=" + std::to_string(declared_mfs_out[i]) +
                                       " but " + std::to_string(fis.outputs[i].terms.size()) + " MF lines found");
  // Rules: "a1 a2 ..., c1 c2 ... (weight) : connection"
  const std::size_t ni = fis.inputs.size(), no = fis.outputs.size();
  for (const auto& [t, m] : rule_lines) {
    Rule r;
    r.mark = m;
    const auto comma = t.find(','), lp = t.find('('), rp = t.find(')'), colon = t.find(':');
    if (comma == std::string::npos || lp == std::string::npos || rp == std::string::npos || colon == std::string::npos ||
        !(comma < lp && lp < rp && rp < colon)) {
      d.error(m, "rule '" + t + "'; expected 'antecedents, consequents (weight) : connection' like '1 2, 3 (1) : 1'");
      continue;
    }
    bool ok = true;
    auto ints = [&](const std::string& s, std::vector<int>& out) {
      for (const auto& w : split_ws(s)) {
        int k = 0;
        if (!parse_int(w, k)) {
          d.error(m, "rule '" + t + "': '" + w + "' is not an integer term index");
          ok = false;
        }
        out.push_back(k);
      }
    };
    ints(t.substr(0, comma), r.ante);
    ints(t.substr(comma + 1, lp - comma - 1), r.cons);
    if (!parse_number(t.substr(lp + 1, rp - lp - 1), r.weight)) {
      d.error(m, "rule '" + t + "': weight '" + trim(t.substr(lp + 1, rp - lp - 1)) + "' is not a number");
      ok = false;
    }
    int conn = 0;
    if (!parse_int(t.substr(colon + 1), conn) || (conn != 1 && conn != 2)) {
      d.error(m, "rule '" + t + "': connection '" + trim(t.substr(colon + 1)) + "'; expected 1 (AND) or 2 (OR)");
      ok = false;
    }
    r.use_or = conn == 2;
    if (ok && (r.ante.size() != ni || r.cons.size() != no)) {
      d.error(m, "rule '" + t + "' has " + std::to_string(r.ante.size()) + " antecedent and " + std::to_string(r.cons.size()) +
                     " consequent indices; expected " + std::to_string(ni) + " and " + std::to_string(no));
      ok = false;
    }
    if (ok) fis.rules.push_back(std::move(r));
  }
  if (declared_rules >= 0 && declared_rules != static_cast<int>(rule_lines.size()))
    d.error(fis.mark, "NumRules=" + std::to_string(declared_rules) + " but " + std::to_string(rule_lines.size()) +
                          " rule lines found under [Rules]");
  if (d.error_count() != before) return false;
  return validate(fis, d);
}

std::string write_fis(const FisSpec& f) {
  std::ostringstream os;
  os << "[System]\nName='" << f.name << "'\nType='" << name_of(f.type) << "'\nVersion=2.0\nNumInputs=" << f.inputs.size()
     << "\nNumOutputs=" << f.outputs.size() << "\nNumRules=" << f.rules.size() << "\nAndMethod='" << name_of(f.and_method)
     << "'\nOrMethod='" << name_of(f.or_method) << "'\nImpMethod='" << name_of(f.imp_method) << "'\nAggMethod='"
     << name_of(f.agg_method) << "'\nDefuzzMethod='" << name_of(f.defuzz) << "'\n";
  auto var = [&](const char* kind, std::size_t i, const Variable& v) {
    os << "\n[" << kind << i + 1 << "]\nName='" << v.name << "'\nRange=[" << fmt(v.lo) << " " << fmt(v.hi)
       << "]\nNumMFs=" << v.terms.size() << "\n";
    for (std::size_t k = 0; k < v.terms.size(); ++k) {
      const auto& t = v.terms[k];
      os << "MF" << k + 1 << "='" << t.name << "':'" << mf_name(t.type) << "',[";
      for (std::size_t j = 0; j < t.params.size(); ++j) os << (j ? " " : "") << fmt(t.params[j]);
      os << "]\n";
    }
  };
  for (std::size_t i = 0; i < f.inputs.size(); ++i) var("Input", i, f.inputs[i]);
  for (std::size_t i = 0; i < f.outputs.size(); ++i) var("Output", i, f.outputs[i]);
  os << "\n[Rules]\n";
  for (const auto& r : f.rules) {
    for (std::size_t i = 0; i < r.ante.size(); ++i) os << (i ? " " : "") << r.ante[i];
    os << ",";
    for (int c : r.cons) os << " " << c;
    os << " (" << fmt(r.weight) << ") : " << (r.use_or ? 2 : 1) << "\n";
  }
  return os.str();
}

// ------------------------------------------------------------------------------------------------
// fuzzylite .fll

namespace {
struct FllTerm {
  const char* fl;
  MfType type;
  int n;
  int order[4];  // MATLAB parameter k = fll parameter order[k]
};
constexpr FllTerm kFll[] = {
    {"Triangle", MfType::Trimf, 3, {0, 1, 2, 0}},
    {"Trapezoid", MfType::Trapmf, 4, {0, 1, 2, 3}},
    {"Gaussian", MfType::Gaussmf, 2, {1, 0, 0, 0}},           // (mean sd) -> [sigma c]
    {"GaussianProduct", MfType::Gauss2mf, 4, {1, 0, 3, 2}},   // (meanA sdA meanB sdB)
    {"Bell", MfType::Gbellmf, 3, {1, 2, 0, 0}},               // (center width slope) -> [a b c]
    {"Sigmoid", MfType::Sigmf, 2, {1, 0, 0, 0}},              // (inflection slope) -> [a c]
    {"SigmoidDifference", MfType::Dsigmf, 4, {1, 0, 2, 3}},   // (left rising falling right)
    {"SigmoidProduct", MfType::Psigmf, 4, {1, 0, 2, 3}},
    {"SShape", MfType::Smf, 2, {0, 1, 0, 0}},
    {"ZShape", MfType::Zmf, 2, {0, 1, 0, 0}},
    {"PiShape", MfType::Pimf, 4, {0, 1, 2, 3}},
    {"Constant", MfType::Constant, 1, {0, 0, 0, 0}},
    {"Linear", MfType::Linear, -1, {0, 0, 0, 0}},
};
}  // namespace

bool read_fll_text(const std::string& text, const std::string& file_name, FisSpec& fis, Diagnostics& d) {
  fis = FisSpec{};
  const auto file = std::make_shared<const std::string>(file_name);
  fis.mark = at(file, 1);
  const std::size_t before = d.error_count();
  std::istringstream is(text);
  std::string line;
  int ln = 0;
  enum class Sec { None, Engine, Input, Output, Rules } sec = Sec::None;
  Variable* var = nullptr;
  std::vector<std::pair<std::string, SourceMark>> rules;
  std::string agg, defuzz, conj, disj, impl;
  SourceMark agg_m, defuzz_m, conj_m, disj_m, impl_m;
  auto same = [&](std::string& slot, SourceMark& slot_m, const std::string& v, const SourceMark& m, const char* what) {
    if (!slot.empty() && slot != v)
      d.error(m, std::string(what) + " '" + v + "' differs from '" + slot + "' at " + slot_m.str() +
                     "; a MATLAB FIS has one for the whole system");
    slot = v;
    slot_m = m;
  };
  while (std::getline(is, line)) {
    ++ln;
    std::string t = trim(line);
    if (const auto h = t.find('#'); h != std::string::npos) t = trim(t.substr(0, h));
    if (t.empty()) continue;
    const SourceMark m = at(file, ln, static_cast<int>(line.find_first_not_of(" \t")) + 1);
    const auto colon = t.find(':');
    if (colon == std::string::npos) {
      d.error(m, "found '" + t + "'; expected 'key: value'");
      continue;
    }
    const std::string key = trim(t.substr(0, colon)), val = trim(t.substr(colon + 1));
    if (key == "Engine") {
      sec = Sec::Engine;
      fis.name = val.empty() ? "fis" : val;
      continue;
    }
    if (key == "InputVariable" || key == "OutputVariable") {
      auto& vs = key == "InputVariable" ? fis.inputs : fis.outputs;
      vs.emplace_back();
      var = &vs.back();
      var->name = val;
      var->mark = m;
      sec = key == "InputVariable" ? Sec::Input : Sec::Output;
      continue;
    }
    if (key == "RuleBlock") {
      sec = Sec::Rules;
      continue;
    }
    if (key == "description") continue;
    if (sec == Sec::Input || sec == Sec::Output) {
      if (key == "enabled" || key == "lock-range" || key == "lock-previous" || key == "lock-valid") {
        if (key == "enabled" && val != "true") d.error(m, "disabled variables are not supported; expected 'enabled: true'");
      } else if (key == "range") {
        const auto w = split_ws(val);
        if (w.size() != 2 || !parse_number(w[0], var->lo) || !parse_number(w[1], var->hi))
          d.error(m, "range '" + val + "'; expected two finite numbers 'lo hi'");
      } else if (key == "default") {
        // MATLAB has no default value: when no rule fires the output is the middle of its range.
      } else if (key == "aggregation" && sec == Sec::Output) {
        same(agg, agg_m, val, m, "aggregation");
      } else if (key == "defuzzifier" && sec == Sec::Output) {
        const auto w = split_ws(val);
        same(defuzz, defuzz_m, w.empty() ? "none" : w[0], m, "defuzzifier");
      } else if (key == "term") {
        auto w = split_ws(val);
        if (w.size() < 2) {
          d.error(m, "term '" + val + "'; expected 'term: <name> <Type> <parameters>'");
          continue;
        }
        const FllTerm* info = nullptr;
        std::vector<std::string> names;
        for (const auto& f : kFll) {
          names.emplace_back(f.fl);
          if (w[1] == f.fl) info = &f;
        }
        if (!info) {
          std::string msg = "term '" + w[0] + "': unknown or unsupported term type '" + w[1] + "'; expected " + quoted_list(names);
          const auto near = closest_match(w[1], names);
          if (!near.empty()) msg += " (did you mean '" + near + "'?)";
          d.error(m, msg);
          continue;
        }
        if (info->type == MfType::Linear) {
          Term term;
          term.name = w[0];
          term.type = MfType::Linear;
          term.mark = m;
          for (std::size_t k = 2; k < w.size(); ++k) {
            double x = 0;
            if (!parse_number(w[k], x)) d.error(m, "term '" + w[0] + "': '" + w[k] + "' is not a finite number");
            term.params.push_back(x);
          }
          var->terms.push_back(std::move(term));
          continue;
        }
        std::vector<double> p;
        bool ok = true;
        for (std::size_t k = 2; k < w.size(); ++k) {
          double x = 0;
          if (!parse_number(w[k], x)) {
            d.error(m, "term '" + w[0] + "': '" + w[k] + "' is not a finite number");
            ok = false;
          }
          p.push_back(x);
        }
        if (!ok) continue;
        // fuzzylite allows a trailing height; MATLAB terms have height 1.
        if (static_cast<int>(p.size()) == info->n + 1) {
          if (p.back() != 1.0) {
            d.error(m, "term '" + w[0] + "': height " + fmt(p.back()) + "; only height 1 is supported (MATLAB has none)");
            continue;
          }
          p.pop_back();
        }
        if (static_cast<int>(p.size()) != info->n) {
          d.error(m, "term '" + w[0] + "': " + info->fl + " has " + std::to_string(p.size()) + " parameters; expected " +
                         std::to_string(info->n));
          continue;
        }
        Term term;
        term.name = w[0];
        term.type = info->type;
        term.mark = m;
        for (int k = 0; k < info->n; ++k) term.params.push_back(p[static_cast<std::size_t>(info->order[k])]);
        var->terms.push_back(std::move(term));
      } else {
        d.error(m, "unknown variable key '" + key + "'; expected enabled, range, lock-range, term" +
                       std::string(sec == Sec::Output ? ", default, lock-previous, aggregation or defuzzifier" : ""));
      }
    } else if (sec == Sec::Rules) {
      if (key == "enabled") {
      } else if (key == "conjunction") same(conj, conj_m, val, m, "conjunction");
      else if (key == "disjunction") same(disj, disj_m, val, m, "disjunction");
      else if (key == "implication") same(impl, impl_m, val, m, "implication");
      else if (key == "activation") {
        if (val != "General" && val != "none")
          d.error(m, "activation '" + val + "'; only 'General' (every rule fires) matches MATLAB");
      } else if (key == "rule") rules.emplace_back(val, m);
      else d.error(m, "unknown rule block key '" + key + "'; expected enabled, conjunction, disjunction, implication, activation or rule");
    } else if (sec == Sec::Engine) {
      d.error(m, "unknown engine key '" + key + "'; expected description, InputVariable, OutputVariable or RuleBlock");
    } else {
      d.error(m, "'" + key + "' before 'Engine:'; expected an fuzzylite .fll file");
    }
  }
  // Operators (fuzzylite names -> MATLAB).
  auto map_op = [&](const std::string& v, const SourceMark& m, const char* what,
                    std::initializer_list<std::pair<const char*, int>> choices, int& out) {
    if (v.empty() || v == "none") return;
    std::vector<std::string> names;
    for (const auto& [n, k] : choices) {
      if (v == n) {
        out = k;
        return;
      }
      names.emplace_back(n);
    }
    d.error(m, std::string(what) + " '" + v + "'; expected " + quoted_list(names) + " (the ones a MATLAB FIS has)");
  };
  int k = 0;
  map_op(conj, conj_m, "conjunction", {{"Minimum", 0}, {"AlgebraicProduct", 1}}, k = 0);
  fis.and_method = k ? AndMethod::Prod : AndMethod::Min;
  map_op(disj, disj_m, "disjunction", {{"Maximum", 0}, {"AlgebraicSum", 1}}, k = 0);
  fis.or_method = k ? OrMethod::Probor : OrMethod::Max;
  map_op(impl, impl_m, "implication", {{"Minimum", 0}, {"AlgebraicProduct", 1}}, k = 0);
  fis.imp_method = k ? ImpMethod::Prod : ImpMethod::Min;
  map_op(agg, agg_m, "aggregation", {{"Maximum", 0}, {"UnboundedSum", 1}, {"AlgebraicSum", 2}}, k = 0);
  fis.agg_method = k == 0 ? AggMethod::Max : k == 1 ? AggMethod::Sum : AggMethod::Probor;
  k = 0;
  map_op(defuzz, defuzz_m, "defuzzifier",
         {{"Centroid", 0}, {"Bisector", 1}, {"MeanOfMaximum", 2}, {"SmallestOfMaximum", 3}, {"LargestOfMaximum", 4},
          {"WeightedAverage", 5}, {"WeightedSum", 6}},
         k);
  constexpr Defuzz kD[] = {Defuzz::Centroid, Defuzz::Bisector, Defuzz::Mom, Defuzz::Som, Defuzz::Lom, Defuzz::Wtaver, Defuzz::Wtsum};
  fis.defuzz = kD[k];
  fis.type = k >= 5 ? FisType::Sugeno : FisType::Mamdani;
  if (fis.inputs.empty() && fis.outputs.empty() && ln > 0 && d.error_count() == before)
    d.error(fis.mark, "no InputVariable or OutputVariable found; expected a fuzzylite .fll file");
  for (const auto& [t, m] : rules) {
    Rule r;
    if (parse_rule_text(t, fis, m, r, d)) fis.rules.push_back(std::move(r));
  }
  if (d.error_count() != before) return false;
  return validate(fis, d);
}

// ------------------------------------------------------------------------------------------------
// Data tree (inline YAML)

bool read_fis_tree(const Node& tree, FisSpec& fis, Diagnostics& d) {
  fis = FisSpec{};
  fis.mark = tree.mark();
  const std::size_t before = d.error_count();
  if (!tree.is_map()) {
    d.error(tree.mark(), std::string("rule base is a ") + tree.kind_name() + "; expected a mapping with type, inputs, outputs, rules");
    return false;
  }
  const std::vector<std::string> keys = {"name", "type", "and", "or", "implication", "aggregation", "defuzz",
                                         "inputs", "outputs", "rules", "table"};
  for (const auto& e : tree.entries()) {
    if (std::find(keys.begin(), keys.end(), e.key) == keys.end()) {
      std::string msg = "unknown rule-base key '" + e.key + "'; expected " + quoted_list(keys);
      const auto near = closest_match(e.key, keys);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      d.error(e.key_mark, msg);
    }
  }
  auto scalar = [&](const char* key, std::string& out) {
    const Node* n = tree.find(key);
    if (!n) return false;
    if (!n->is_scalar()) {
      d.error(n->mark(), std::string("'") + key + "' is a " + n->kind_name() + "; expected a word");
      return false;
    }
    out = n->text();
    return true;
  };
  std::string s;
  if (scalar("name", s)) fis.name = s;
  if (scalar("type", s)) pick(s, kTypes, fis.type, tree.find("type")->mark(), "system type", d);
  fis.defuzz = fis.type == FisType::Sugeno ? Defuzz::Wtaver : Defuzz::Centroid;
  if (scalar("and", s)) pick(s, kAnd, fis.and_method, tree.find("and")->mark(), "'and' method", d);
  if (scalar("or", s)) pick(s, kOr, fis.or_method, tree.find("or")->mark(), "'or' method", d);
  if (scalar("implication", s)) pick(s, kImp, fis.imp_method, tree.find("implication")->mark(), "implication", d);
  if (scalar("aggregation", s)) pick(s, kAgg, fis.agg_method, tree.find("aggregation")->mark(), "aggregation", d);
  if (scalar("defuzz", s)) pick(s, kDefuzz, fis.defuzz, tree.find("defuzz")->mark(), "defuzzification", d);
  auto vars = [&](const char* key, std::vector<Variable>& out) {
    const Node* n = tree.find(key);
    if (!n) {
      d.error(tree.mark(), std::string("rule base has no '") + key + "'; expected a mapping of variable names");
      return;
    }
    if (!n->is_map()) {
      d.error(n->mark(), std::string("'") + key + "' is a " + n->kind_name() + "; expected a mapping name: {range, terms}");
      return;
    }
    for (const auto& e : n->entries()) {
      Variable v;
      v.name = e.key;
      v.mark = e.key_mark;
      const Node& b = e.value;
      if (!b.is_map()) {
        d.error(b.mark(), "variable '" + e.key + "' is a " + b.kind_name() + "; expected {range: [lo, hi], terms: {...}}");
        continue;
      }
      for (const auto& be : b.entries())
        if (be.key != "range" && be.key != "terms")
          d.error(be.key_mark, "unknown variable key '" + be.key + "'; expected 'range' or 'terms'");
      const Node* r = b.find("range");
      double lo = 0, hi = 0;
      if (!r || !r->is_list() || r->items().size() != 2 || !r->items()[0].as_double(lo) || !r->items()[1].as_double(hi))
        d.error(r ? r->mark() : b.mark(), "variable '" + e.key + "': expected 'range: [lo, hi]' with two numbers");
      v.lo = lo;
      v.hi = hi;
      const Node* ts = b.find("terms");
      if (!ts || !ts->is_map()) {
        d.error(ts ? ts->mark() : b.mark(), "variable '" + e.key + "': expected 'terms: {name: [mf, params...], ...}'");
        out.push_back(std::move(v));
        continue;
      }
      for (const auto& te : ts->entries()) {
        Term t;
        t.name = te.key;
        t.mark = te.key_mark;
        const Node& tv = te.value;
        if (!tv.is_list() || tv.items().empty() || !tv.items()[0].is_scalar()) {
          d.error(tv.mark(), "term '" + te.key + "': expected [mf, parameters...] like [trimf, -1, 0, 1]");
          continue;
        }
        if (!parse_mf_name(tv.items()[0].text(), t.type, tv.items()[0].mark(), d)) continue;
        bool ok = true;
        for (std::size_t k = 1; k < tv.items().size(); ++k) {
          double x = 0;
          if (!tv.items()[k].as_double(x)) {
            d.error(tv.items()[k].mark(), "term '" + te.key + "': '" + tv.items()[k].text() + "' is not a number");
            ok = false;
          }
          t.params.push_back(x);
        }
        if (ok) v.terms.push_back(std::move(t));
      }
      out.push_back(std::move(v));
    }
  };
  vars("inputs", fis.inputs);
  vars("outputs", fis.outputs);
  if (d.error_count() != before) return false;
  if (const Node* rs = tree.find("rules")) {
    if (!rs->is_list()) d.error(rs->mark(), std::string("'rules' is a ") + rs->kind_name() + "; expected a list of rule strings");
    else
      for (const auto& it : rs->items()) {
        if (!it.is_scalar()) {
          d.error(it.mark(), "a rule is a " + std::string(it.kind_name()) + "; expected a string 'if ... then ...'");
          continue;
        }
        Rule r;
        if (parse_rule_text(it.text(), fis, it.mark(), r, d)) fis.rules.push_back(std::move(r));
      }
  }
  if (const Node* tb = tree.find("table")) {
    std::vector<const Node*> tables;
    if (tb->is_list()) for (const auto& it : tb->items()) tables.push_back(&it);
    else tables.push_back(tb);
    for (const Node* t : tables) {
      auto var_index = [&](const char* key, const std::vector<Variable>& vs) {
        const Node* n = t->is_map() ? t->find(key) : nullptr;
        if (!n || !n->is_scalar()) {
          d.error(t->mark(), std::string("table: expected '") + key + ": <variable name>'");
          return -1;
        }
        for (std::size_t k = 0; k < vs.size(); ++k)
          if (vs[k].name == n->text()) return static_cast<int>(k);
        std::vector<std::string> names;
        for (const auto& v : vs) names.push_back(v.name);
        d.error(n->mark(), std::string("table: ") + key + " '" + n->text() + "' is not a variable; expected " + quoted_list(names));
        return -1;
      };
      const int ri = var_index("rows", fis.inputs), ci = var_index("cols", fis.inputs), oi = var_index("output", fis.outputs);
      if (ri < 0 || ci < 0 || oi < 0) continue;
      if (ri == ci) {
        d.error(t->mark(), "table: rows and cols name the same input");
        continue;
      }
      const auto& rv = fis.inputs[static_cast<std::size_t>(ri)];
      const auto& cv = fis.inputs[static_cast<std::size_t>(ci)];
      const auto& ov = fis.outputs[static_cast<std::size_t>(oi)];
      const Node* cells = t->find("cells");
      if (!cells || !cells->is_list() || cells->items().size() != rv.terms.size()) {
        d.error(cells ? cells->mark() : t->mark(), "table: expected 'cells' with " + std::to_string(rv.terms.size()) +
                                                       " rows (one per term of '" + rv.name + "')");
        continue;
      }
      for (std::size_t a = 0; a < rv.terms.size(); ++a) {
        const Node& row = cells->items()[a];
        if (!row.is_list() || row.items().size() != cv.terms.size()) {
          d.error(row.mark(), "table row " + std::to_string(a + 1) + ": expected a list of " + std::to_string(cv.terms.size()) +
                                  " output terms (one per term of '" + cv.name + "')");
          continue;
        }
        for (std::size_t b = 0; b < cv.terms.size(); ++b) {
          const Node& cell = row.items()[b];
          const std::string name = cell.is_scalar() ? cell.text() : std::string{};
          if (name.empty() || name == "-") continue;
          const int ti = ov.find_term(name);
          if (ti < 0) {
            std::vector<std::string> tn;
            for (const auto& x : ov.terms) tn.push_back(x.name);
            std::string msg = "table cell '" + name + "' is not a term of '" + ov.name + "'; expected " + quoted_list(tn);
            const auto near = closest_match(name, tn);
            if (!near.empty()) msg += " (did you mean '" + near + "'?)";
            d.error(cell.mark(), msg);
            continue;
          }
          Rule r;
          r.mark = cell.mark();
          r.ante.assign(fis.inputs.size(), 0);
          r.cons.assign(fis.outputs.size(), 0);
          r.ante[static_cast<std::size_t>(ri)] = static_cast<int>(a) + 1;
          r.ante[static_cast<std::size_t>(ci)] = static_cast<int>(b) + 1;
          r.cons[static_cast<std::size_t>(oi)] = ti + 1;
          fis.rules.push_back(std::move(r));
        }
      }
    }
  }
  if (d.error_count() != before) return false;
  return validate(fis, d);
}

bool read_rule_base_file(const std::string& path, FisSpec& out, Diagnostics& d, const SourceMark& from) {
  auto ends = [&](const char* ext) {
    const std::string e(ext);
    return path.size() >= e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
  };
  const bool fis = ends(".fis"), fll = ends(".fll");
  if (!fis && !fll) {
    d.error(from, "rule-base file '" + path + "': unknown extension; expected .fis (MATLAB) or .fll (fuzzylite)");
    return false;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    d.error(from, "cannot open rule-base file '" + path + "'");
    return false;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  if (text.size() > (8u << 20) || text.find('\0') != std::string::npos) {
    d.error(from, "rule-base file '" + path + "' is binary or larger than 8 MiB; expected a text file");
    return false;
  }
  return fis ? read_fis_text(text, path, out, d) : read_fll_text(text, path, out, d);
}

}  // namespace plcrt::fuzzy
