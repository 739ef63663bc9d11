// Seed 000 Tables 2-4 (fuzzy rules for dKp, dKi, dKd; rows e, columns de). The extracted tables
// have defects (DESIGN.md); each decision is written next to the data and pinned by
// tests/fuzzy/pid_gains_test.cpp. The reference for the decisions is the classic fuzzy
// self-tuning PID rule tables (Liu Jinkun, "Advanced PID Control and MATLAB Simulation",
// which the paper's tables reproduce row for row wherever they are intact).
#include "plcrt/blocks/fuzzy/pid_gains.hpp"

namespace plcrt::fuzzy {

// Table 2 (dKp). Rows NM..PB match the classic table cell for cell. The NB row was extracted as
// [blank, PB, PB, PM, PM, PS, ZO]: the classic row PB PB PM PM PS ZO ZO shifted right by one cell
// with its first cell lost. Decision: the classic row PB PB PM PM PS ZO ZO (the extracted cells
// shifted back by one; the one cell not in the extraction, de = PB, is the classic ZO).
const PidTable& dkp_table() {
  static const PidTable t = {{
      {"PB", "PB", "PM", "PM", "PS", "ZO", "ZO"},  // e = NB (decided, see above)
      {"PB", "PB", "PM", "PS", "PS", "ZO", "NS"},  // e = NM
      {"PM", "PM", "PM", "PS", "ZO", "NS", "NS"},  // e = NS
      {"PM", "PM", "PS", "ZO", "NS", "NM", "NM"},  // e = ZO
      {"PS", "PS", "ZO", "NS", "NS", "NM", "NM"},  // e = PS
      {"PS", "ZO", "NS", "NM", "NM", "NM", "NB"},  // e = PM
      {"ZO", "ZO", "NM", "NM", "NM", "NB", "NB"},  // e = PB
  }};
  return t;
}

// Table 3 (dKi). The PS row was extracted as NM NS ZO NS PS PM PB; the classic row has PS in the
// de = ZO cell. Decision: PS. Reason besides the classic table: the de = ZO column is otherwise
// antisymmetric in e (NM NS NS ZO ? PS PM), and the cell mirrors (NS, ZO) = NS, so it is PS; with
// NS, dKi(e, 0) would dip back to negative for small positive errors.
const PidTable& dki_table() {
  static const PidTable t = {{
      {"NB", "NB", "NM", "NM", "NS", "ZO", "ZO"},  // e = NB
      {"NB", "NB", "NM", "NS", "NS", "ZO", "ZO"},  // e = NM
      {"NB", "NM", "NS", "NS", "ZO", "PS", "PS"},  // e = NS
      {"NM", "NM", "NS", "ZO", "PS", "PM", "PM"},  // e = ZO
      {"NM", "NS", "ZO", "PS", "PS", "PM", "PB"},  // e = PS (de = ZO cell decided: PS)
      {"ZO", "ZO", "PS", "PS", "PM", "PB", "PB"},  // e = PM
      {"ZO", "ZO", "PS", "PM", "PM", "PB", "PB"},  // e = PB
  }};
  return t;
}

// Table 4 (dKd). The NB row was extracted empty; the NM row (PS NS NB NB NB NB PS) is the classic
// NB row with one cell changed, the NS row (ZO NS NM NM NM NS ZO) lies between the classic NM and
// NS rows, and rows ZO..PB equal the classic ones. The extraction thus lost a row and shifted the
// remaining ones; no consistent 7x7 table can be rebuilt from the paper alone. Decision: the
// classic dKd table in full (its rows ZO..PB are the paper's rows verbatim).
const PidTable& dkd_table() {
  static const PidTable t = {{
      {"PS", "NS", "NB", "NB", "NB", "NM", "PS"},  // e = NB (classic; missing in the extraction)
      {"PS", "NS", "NB", "NM", "NM", "NS", "ZO"},  // e = NM (classic)
      {"ZO", "NS", "NM", "NM", "NS", "NS", "ZO"},  // e = NS (classic)
      {"ZO", "NS", "NS", "NS", "NS", "NS", "ZO"},  // e = ZO
      {"ZO", "ZO", "ZO", "ZO", "ZO", "ZO", "ZO"},  // e = PS
      {"PB", "NS", "PS", "PS", "PS", "PS", "PB"},  // e = PM
      {"PB", "PM", "PM", "PM", "PS", "PS", "PB"},  // e = PB
  }};
  return t;
}

namespace {
Variable seven(const std::string& name, double half) {
  Variable v;
  v.name = name;
  v.lo = -half;
  v.hi = half;
  const double step = half / 3.0;
  for (int k = 0; k < 7; ++k) {
    const double c = (k - 3) * step;
    Term t;
    t.name = kPidTerms[static_cast<std::size_t>(k)];
    t.type = MfType::Trimf;
    // End terms are shoulders at the range edges (value 1 at the edge), the rest triangles.
    t.params = {k == 0 ? c : c - step, c, k == 6 ? c : c + step};
    v.terms.push_back(std::move(t));
  }
  return v;
}
int index_of(const char* label) {
  for (int k = 0; k < 7; ++k)
    if (std::string(kPidTerms[static_cast<std::size_t>(k)]) == label) return k + 1;
  return 0;
}
}  // namespace

FisSpec pid_gain_fis() {
  FisSpec f;
  f.name = "seed000_fuzzy_pid_gains";
  f.type = FisType::Mamdani;  // seed 000 §4.1: Mamdani inference, centre-of-area defuzzification
  f.inputs = {seven("e", 3.0), seven("de", 3.0)};
  f.outputs = {seven("dkp", 1.0), seven("dki", 1.0), seven("dkd", 1.0)};
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b) {
      Rule r;
      r.ante = {a + 1, b + 1};
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      r.cons = {index_of(dkp_table()[ua][ub]), index_of(dki_table()[ua][ub]), index_of(dkd_table()[ua][ub])};
      f.rules.push_back(std::move(r));
    }
  return f;
}

}  // namespace plcrt::fuzzy
