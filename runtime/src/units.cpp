#include "plcrt/runtime/units.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>

namespace plcrt {
namespace {

// Dimension indices.
enum { M = 0, KG, S, A, K, MOL, CD, RAD };

Dimension dim(std::initializer_list<std::pair<int, int>> e) {
  Dimension d;
  for (auto [i, p] : e) d.e[static_cast<std::size_t>(i)] = p;
  return d;
}

struct UnitDef {
  double scale;
  Dimension d;
  bool prefixable;
  PressureRef ref = PressureRef::None;
};

const std::map<std::string, UnitDef>& units() {
  static const std::map<std::string, UnitDef> u = [] {
    std::map<std::string, UnitDef> m;
    const double g0 = 9.80665;  // standard gravity, for kgf (ISO 80000-4)
    m["1"] = {1, {}, false};
    m["%"] = {0.01, {}, false};
    m["m"] = {1, dim({{M, 1}}), true};
    m["in"] = {0.0254, dim({{M, 1}}), false};
    m["g"] = {1e-3, dim({{KG, 1}}), true};
    m["t"] = {1e3, dim({{KG, 1}}), false};
    m["s"] = {1, dim({{S, 1}}), true};
    m["min"] = {60, dim({{S, 1}}), false};
    m["h"] = {3600, dim({{S, 1}}), false};
    m["Hz"] = {1, dim({{S, -1}}), true};
    m["rpm"] = {2 * std::numbers::pi / 60, dim({{RAD, 1}, {S, -1}}), false};
    m["A"] = {1, dim({{A, 1}}), true};
    m["K"] = {1, dim({{K, 1}}), false};
    m["mol"] = {1, dim({{MOL, 1}}), false};
    m["rad"] = {1, dim({{RAD, 1}}), true};
    m["deg"] = {std::numbers::pi / 180, dim({{RAD, 1}}), false};
    m["N"] = {1, dim({{KG, 1}, {M, 1}, {S, -2}}), true};
    m["kgf"] = {g0, dim({{KG, 1}, {M, 1}, {S, -2}}), false};
    m["Pa"] = {1, dim({{KG, 1}, {M, -1}, {S, -2}}), true};
    m["bar"] = {1e5, dim({{KG, 1}, {M, -1}, {S, -2}}), true};  // mbar
    m["psi"] = {6894.757293168, dim({{KG, 1}, {M, -1}, {S, -2}}), false};
    // Gauge and absolute pressures: the same scale, a reference the conversion honours.
    const Dimension pa = dim({{KG, 1}, {M, -1}, {S, -2}});
    m["Pa(g)"] = {1, pa, true, PressureRef::Gauge};
    m["Pa(a)"] = {1, pa, true, PressureRef::Absolute};
    m["bar(g)"] = {1e5, pa, true, PressureRef::Gauge};
    m["bar(a)"] = {1e5, pa, true, PressureRef::Absolute};
    m["barg"] = {1e5, pa, true, PressureRef::Gauge};
    m["bara"] = {1e5, pa, true, PressureRef::Absolute};
    m["psig"] = {6894.757293168, pa, false, PressureRef::Gauge};
    m["psia"] = {6894.757293168, pa, false, PressureRef::Absolute};
    m["J"] = {1, dim({{KG, 1}, {M, 2}, {S, -2}}), true};
    m["W"] = {1, dim({{KG, 1}, {M, 2}, {S, -3}}), true};
    m["V"] = {1, dim({{KG, 1}, {M, 2}, {S, -3}, {A, -1}}), true};
    m["Ohm"] = {1, dim({{KG, 1}, {M, 2}, {S, -3}, {A, -2}}), true};
    m["L"] = {1e-3, dim({{M, 3}}), true};  // litre (mL, dL)
    return m;
  }();
  return u;
}

bool prefix_scale(char c, double& s) {
  switch (c) {
    case 'n': s = 1e-9; return true;
    case 'u': s = 1e-6; return true;
    case 'm': s = 1e-3; return true;
    case 'c': s = 1e-2; return true;
    case 'd': s = 1e-1; return true;
    case 'k': s = 1e3; return true;
    case 'M': s = 1e6; return true;
    case 'G': s = 1e9; return true;
    default: return false;
  }
}

bool lookup_symbol(const std::string& sym, UnitDef& out) {
  const auto& u = units();
  auto it = u.find(sym);
  if (it != u.end()) { out = it->second; return true; }
  // "µ" (UTF-8 C2 B5) as micro.
  std::string s = sym;
  double ps = 1;
  if (s.size() > 2 && static_cast<unsigned char>(s[0]) == 0xC2 && static_cast<unsigned char>(s[1]) == 0xB5) {
    ps = 1e-6;
    s = s.substr(2);
  } else if (s.size() > 1 && prefix_scale(s[0], ps)) {
    s = s.substr(1);
  } else {
    return false;
  }
  it = u.find(s);
  if (it == u.end() || !it->second.prefixable) return false;
  out = it->second;
  out.scale *= ps;
  return true;
}

}  // namespace

std::string Dimension::str() const {
  static const char* names[] = {"m", "kg", "s", "A", "K", "mol", "cd", "rad"};
  std::string num, den;
  for (std::size_t i = 0; i < e.size(); ++i) {
    int p = e[i];
    if (p == 0) continue;
    std::string& t = p > 0 ? num : den;
    if (!t.empty()) t += "*";
    t += names[i];
    if (std::abs(p) != 1) t += "^" + std::to_string(std::abs(p));
  }
  if (num.empty()) num = "1";
  return den.empty() ? num : num + "/" + den;
}

std::optional<UnitValue> parse_unit(const std::string& unit_in, std::string* error) {
  // Trim.
  std::size_t b = unit_in.find_first_not_of(" \t");
  std::size_t e = unit_in.find_last_not_of(" \t");
  std::string unit = b == std::string::npos ? std::string() : unit_in.substr(b, e - b + 1);
  UnitValue v;
  if (unit.empty() || unit == "1") return v;
  if (unit == "degC" || unit == "°C") {
    v.offset = 273.15;
    v.dim.e[K] = 1;
    return v;
  }
  // term (('*'|'/') term)*, term = symbol ('^' int)?
  std::size_t i = 0;
  int sign = 1;
  while (i < unit.size()) {
    std::size_t j = i;
    while (j < unit.size() && unit[j] != '*' && unit[j] != '/' && unit[j] != '^' && unit[j] != ' ' &&
           unit.compare(j, 2, "\xC2\xB7") != 0)
      ++j;
    std::string sym = unit.substr(i, j - i);
    int power = 1;
    if (j < unit.size() && unit[j] == '^') {
      std::size_t k = j + 1;
      std::size_t k0 = k;
      if (k < unit.size() && unit[k] == '-') ++k;
      while (k < unit.size() && std::isdigit(static_cast<unsigned char>(unit[k]))) ++k;
      if (k == k0 || (k == k0 + 1 && unit[k0] == '-')) {
        if (error) *error = "expected an integer exponent after '^' in '" + unit + "'";
        return std::nullopt;
      }
      // from_chars: no exception on an absurd exponent ("m^99999999999"), just an error.
      const auto [pe, ec] = std::from_chars(unit.data() + k0, unit.data() + k, power);
      if (ec != std::errc() || pe != unit.data() + k || power < -12 || power > 12) {
        if (error) *error = "exponent out of range in '" + unit + "'";
        return std::nullopt;
      }
      j = k;
    }
    UnitDef d;
    if (sym.empty() || !lookup_symbol(sym, d)) {
      if (error) *error = "unknown unit '" + (sym.empty() ? unit : sym) + "'";
      return std::nullopt;
    }
    if (d.ref != PressureRef::None) {
      // A gauge or absolute pressure is a point on a scale, not a factor: only alone.
      if (i != 0 || j < unit.size()) {
        if (error) *error = "'" + sym + "' (a gauge or absolute pressure) cannot be part of a compound unit in '" + unit + "'";
        return std::nullopt;
      }
      v.ref = d.ref;
    }
    v.scale *= std::pow(d.scale, sign * power);
    for (std::size_t q = 0; q < v.dim.e.size(); ++q) v.dim.e[q] += sign * power * d.d.e[q];
    if (j >= unit.size()) break;
    if (unit[j] == '/') sign = -1;
    else if (unit[j] == '*' || unit[j] == ' ') { /* keeps sign: "N*s/m" = N*s/m, after '/' stays in den */ }
    j += unit.compare(j, 2, "\xC2\xB7") == 0 ? 2 : 1;
    i = j;
  }
  return v;
}

bool parse_quantity(const std::string& text, const std::string& target, double& si, std::string& error) {
  std::size_t b = text.find_first_not_of(" \t");
  if (b == std::string::npos) {
    error = "expected a number, found an empty value";
    return false;
  }
  const char* s = text.data() + b;
  const char* end = text.data() + text.size();
  if (*s == '+') ++s;
  double num = 0;
  auto [p, ec] = std::from_chars(s, end, num);
  if (ec != std::errc() || p == s) {
    error = "expected a number" + std::string(target == "1" ? "" : " with unit " + target) + ", found '" + text + "'";
    return false;
  }
  if (!std::isfinite(num)) {
    error = "expected a finite number, found '" + text + "'";
    return false;
  }
  std::string unit(p, end);
  std::size_t ub = unit.find_first_not_of(" \t");
  unit = ub == std::string::npos ? std::string() : unit.substr(ub);
  while (!unit.empty() && (unit.back() == ' ' || unit.back() == '\t')) unit.pop_back();
  const bool any = target == kSignalUnit;
  auto tgt = any ? std::optional<UnitValue>(UnitValue{}) : parse_unit(target, &error);
  if (!tgt) {
    error = "internal: parameter unit '" + target + "': " + error;
    return false;
  }
  if (unit.empty()) {
    si = num;  // plain numbers are SI (in the parameter's pressure convention)
    return true;
  }
  std::string uerr;
  auto u = parse_unit(unit, &uerr);
  if (!u) {
    error = uerr + " in '" + text + "'; expected a quantity in " + (any ? std::string("any unit") : target) + " (e.g. " +
            unit_examples(target) + ")";
    return false;
  }
  if (any) {
    // In the unit of the signal: any dimension, converted to SI (the block checks that its
    // values agree with each other).
    if (u->ref != PressureRef::None) {
      error = "'" + unit + "' is a gauge or absolute pressure; a signal value takes 'bar' or 'Pa' in the signal's own convention";
      return false;
    }
    si = num * u->scale + u->offset;
    return true;
  }
  if (u->ref != PressureRef::None && tgt->ref == PressureRef::None && tgt->dim == u->dim) {
    error = "'" + unit + "' says gauge or absolute, but this value is a pressure difference; write it in 'bar' or 'Pa'";
    return false;
  }
  Dimension want = tgt->dim, got = u->dim;
  // Angles: rad is dimensionless in SI; allow "deg" or "rad" where "1" is expected only if the
  // parameter itself is an angle, and a plain ratio unit ("%") where "1" is expected.
  if (!(want == got)) {
    error = "unit '" + unit + "' (" + got.str() + ") does not fit; expected " + target + " (" + want.str() +
            "), e.g. " + unit_examples(target);
    return false;
  }
  si = num * u->scale + u->offset;
  // A pressure given in the other convention than the parameter's: shift by one atmosphere.
  if (u->ref == PressureRef::Gauge && tgt->ref == PressureRef::Absolute) si += kStandardAtmosphere;
  if (u->ref == PressureRef::Absolute && tgt->ref == PressureRef::Gauge) si -= kStandardAtmosphere;
  if (tgt->offset != 0 || tgt->scale != 1) si = (si - tgt->offset) / tgt->scale;
  if (!std::isfinite(si)) {
    error = "'" + text + "' is beyond the range of numbers (it converts to infinity in " + target + ")";
    return false;
  }
  return true;
}

bool whole_scans(double seconds, double period, std::int64_t max_scans, std::int64_t& out, std::string& error) {
  // Every double -> integer conversion of a time goes through here: a cast of a double outside
  // the target's range is undefined behaviour (C++20 [conv.fpint]) and in practice wraps to a
  // negative count, so the range is checked on the double first.
  if (!std::isfinite(seconds) || !std::isfinite(period) || !(period > 0)) {
    error = "is not a finite time (" + std::to_string(seconds) + " s at a period of " + std::to_string(period) + " s)";
    return false;
  }
  if (seconds < 0) {
    error = "is negative (" + format_seconds(seconds) + ")";
    return false;
  }
  const double n = std::round(seconds / period);
  if (!(n <= static_cast<double>(max_scans))) {
    error = "is " + format_seconds(seconds) + ", " + format_count(seconds / period) + " scans of " +
            format_seconds(period) + "; at most " + format_count(static_cast<double>(max_scans)) + " scans are accepted";
    return false;
  }
  out = static_cast<std::int64_t>(n);
  return true;
}

std::string format_seconds(double s) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g s", s);
  return buf;
}

std::string format_count(double n) {
  char buf[48];
  if (std::abs(n) < 1e15) std::snprintf(buf, sizeof buf, "%.0f", n);
  else std::snprintf(buf, sizeof buf, "%.3g", n);
  return buf;
}

std::string si_unit_name(const Dimension& d) {
  // The first named unit of that dimension (each parses to scale 1, so it is the SI unit).
  static const char* named[] = {"m", "kg", "s", "A", "K", "rad", "Hz", "Pa", "N", "J", "W", "V", "Ohm",
                                "m/s", "m/s^2", "m^3", "rad/s", "N*s/m", "N/m"};
  for (const char* n : named) {
    auto u = parse_unit(n);
    if (u && u->dim == d) return n;
  }
  const std::string s = d.str();
  return s == "1" ? std::string() : s;
}

std::string quantity_si_unit(const std::string& text) {
  std::size_t b = text.find_first_not_of(" \t+");
  if (b == std::string::npos) return {};
  double num = 0;
  auto [p, ec] = std::from_chars(text.data() + b, text.data() + text.size(), num);
  if (ec != std::errc()) return {};
  std::string unit(p, text.data() + text.size());
  std::size_t ub = unit.find_first_not_of(" \t");
  if (ub == std::string::npos) return {};
  auto u = parse_unit(unit.substr(ub));
  return u ? si_unit_name(u->dim) : std::string();
}

std::string unit_examples(const std::string& target) {
  static const std::map<std::string, std::string> ex = {
      {"s", "'1 ms', '20 us', '2 s'"},   {"m", "'670 mm', '0.06 m'"},
      {"Pa", "'6 bar', '600 kPa'"},       {"K", "'24 degC', '297 K'"},
      {"rad", "'10 deg', '0.5 rad'"},     {"m/s", "'50 mm/s'"},
      {"N", "'35 N', '3.5 kgf'"},         {"kg", "'46 kg', '250 g'"},
      {"Hz", "'50 Hz', '2 kHz'"},         {"V", "'5 V', '250 mV'"},
      {"A", "'300 mA'"},                  {"1", "a plain number"},
      {"Pa(g)", "'6 bar' (gauge), '6 barg', '7.01325 bara'"},
      {"Pa(a)", "'7 bar' (absolute), '7 bara', '6 barg'"},
      {"any", "'300 mm', '6 bar', '2 V' or a plain SI number"},
  };
  auto it = ex.find(target);
  return it != ex.end() ? it->second : "'<number> " + target + "'";
}

}  // namespace plcrt
