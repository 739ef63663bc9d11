// lookup.table1d, lookup.table2d, rate.hold, rate.delay.
#include <cmath>

#include "basic.hpp"
#include "basic_math.hpp"

namespace plcrt::basic {
namespace {

using std::size_t;
inline size_t us(int i) { return static_cast<size_t>(i); }

// Breakpoints need >= 2 entries, strictly increasing; reports the first index that breaks it
// (and every later one, so a user fixing a shuffled table sees them all).
bool check_breakpoints(const ParamSet& p, const std::string& name, const BlockContext& c, Diagnostics& d) {
  const auto& b = p.vec(name);
  bool ok = true;
  if (b.size() < 2) {
    d.error(p.mark(name), blk::where(c) + ": '" + name + "' has " + std::to_string(b.size()) +
                              " element" + (b.size() == 1 ? "" : "s") + "; expected at least 2");
    return false;
  }
  for (size_t i = 1; i < b.size(); ++i) {
    if (!(b[i] > b[i - 1])) {
      d.error(p.mark(name), blk::where(c) + ": '" + name + "' must be strictly increasing; element " + std::to_string(i) +
                                " (" + std::to_string(b[i]) + ") is not above element " + std::to_string(i - 1) + " (" +
                                std::to_string(b[i - 1]) + ")");
      ok = false;
    }
  }
  return ok;
}

class Table1d final : public Block {
 public:
  Table1d(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), bp_(p.vec("breakpoints")), v_(p.vec("values")) {
    const std::string& in = p.text("interpolation");
    in_ = in == "linear" ? math::Interp::Linear : in == "nearest" ? math::Interp::Nearest : math::Interp::Previous;
    ex_ = p.text("extrapolation") == "linear" ? math::Extrap::Linear : math::Extrap::Clamp;
    check_breakpoints(p, "breakpoints", c, d);
    if (v_.size() != bp_.size())
      d.error(p.mark("values"), blk::where(c) + ": 'values' has " + std::to_string(v_.size()) + " elements; expected " +
                                    std::to_string(bp_.size()) + ", one per breakpoint");
    if (ex_ == math::Extrap::Linear && in_ != math::Interp::Linear)
      d.error(p.mark("extrapolation"), blk::where(c) + ": extrapolation 'linear' needs interpolation 'linear', found '" +
                                           in + "'; use extrapolation 'clamp'");
    add_input("u", width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = math::interp1(bp_, v_, u[0][us(e)], in_, ex_);
    return BlockStatus::Ok;
  }

 private:
  int width_;
  std::vector<double> bp_, v_;
  math::Interp in_ = math::Interp::Linear;
  math::Extrap ex_ = math::Extrap::Clamp;
};

class Table2d final : public Block {
 public:
  Table2d(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : rb_(p.vec("row_breakpoints")), cb_(p.vec("col_breakpoints")), t_(p.mat("table")) {
    ex_ = p.text("extrapolation") == "linear" ? math::Extrap::Linear : math::Extrap::Clamp;
    check_breakpoints(p, "row_breakpoints", c, d);
    check_breakpoints(p, "col_breakpoints", c, d);
    if (us(t_.rows) != rb_.size() || us(t_.cols) != cb_.size())
      d.error(p.mark("table"), blk::where(c) + ": 'table' is " + std::to_string(t_.rows) + "x" + std::to_string(t_.cols) +
                                   "; expected " + std::to_string(rb_.size()) + "x" + std::to_string(cb_.size()) +
                                   " (one row per row breakpoint, one column per column breakpoint)");
    add_input("row", 1, "", "coordinate along row_breakpoints");
    add_input("col", 1, "", "coordinate along col_breakpoints");
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    y[0][0] = math::interp2(rb_, cb_, t_.data, u[0][0], u[1][0], ex_);
    return BlockStatus::Ok;
  }

 private:
  std::vector<double> rb_, cb_;
  Matrix t_;
  math::Extrap ex_ = math::Extrap::Clamp;
};

// Zero-order hold across rates: y = u each time the block's task runs; between its runs the
// signal keeps the last value (the executor writes outputs only when a block runs).
class Hold final : public Block {
 public:
  Hold(const ParamSet& p, const BlockContext&, Diagnostics&) : width_(static_cast<int>(p.integer("width"))) {
    add_input("u", width_);
    add_output("y", width_);
    mark_rate_transition();
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = u[0][us(e)];
    return BlockStatus::Ok;
  }

 private:
  int width_;
};

// Unit delay in the block's own task, across rates: y_k = u from its previous run; no direct
// feedthrough, so the reader never sees a half-updated value of the other task.
class RateDelay final : public Block {
 public:
  RateDelay(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), init_(p.vec("initial")) {
    blk::check_size(p, "initial", us(width_), c, d, true);
    add_input("u", width_);
    add_output("y", width_);
    set_no_feedthrough();
    declare_state({{"held", width_}});
    mark_rate_transition();
  }
  void initialize(State s) const override {
    for (int e = 0; e < width_; ++e) s.x[us(e)] = blk::elem(init_, us(e));
  }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = x.x[us(e)];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    for (int e = 0; e < width_; ++e) x.x[us(e)] = u[0][us(e)];
  }

 private:
  int width_;
  std::vector<double> init_;
};

}  // namespace

void register_lookup_rate(Registry& r) {
  r.add({.name = "lookup.table1d",
         .summary = "1-D lookup table: linear, nearest or previous interpolation; clamp or linear extrapolation.",
         .doc = "Breakpoints b_0 < b_1 < ... (>= 2), values v_i. linear: y = v_i + (u - b_i)(v_{i+1} - v_i)/(b_{i+1} - b_i) "
                "on [b_i, b_{i+1}]; nearest: the value of the closer breakpoint (a tie goes to the upper); previous: "
                "v_i of the largest b_i <= u. Outside [b_0, b_n]: clamp holds the end value; linear (only with linear "
                "interpolation) extends the end segment. Element-wise over `width`; values are tunable.",
         .reference = "Simulink 1-D Lookup Table block",
         .params = {vector_param("breakpoints", "1", "strictly increasing input breakpoints"),
                    vector_param("values", "1", "table values, one per breakpoint").tune(),
                    enum_param("interpolation", {"linear", "nearest", "previous"}, "between breakpoints").def("linear"),
                    enum_param("extrapolation", {"clamp", "linear"}, "outside the breakpoints").def("clamp"),
                    int_param("width", "number of elements of u and y").def("1").at_least(1)},
         .example = {{"breakpoints", "[-1, 0, 2]"}, {"values", "[3, 1, 5]"}},
         .factory = blk::factory<Table1d>()});
  r.add({.name = "lookup.table2d",
         .summary = "2-D lookup table, bilinear on a grid.",
         .doc = "table[i][j] = f(row_breakpoints[i], col_breakpoints[j]). Inside cell [r_i, r_{i+1}] x [c_j, c_{j+1}]: "
                "y = (1-a)(1-b) t_ij + (1-a) b t_i,j+1 + a (1-b) t_i+1,j + a b t_i+1,j+1 with a, b the fractional "
                "positions along row and column. clamp: each coordinate is clamped to its range first; linear: the "
                "edge cell's surface is extended. Inputs `row`, `col`; the table is tunable (same shape).",
         .reference = "Simulink 2-D Lookup Table block (linear interpolation)",
         .params = {vector_param("row_breakpoints", "1", "strictly increasing breakpoints of input `row`"),
                    vector_param("col_breakpoints", "1", "strictly increasing breakpoints of input `col`"),
                    matrix_param("table", "1", "values, one row per row breakpoint").tune(),
                    enum_param("extrapolation", {"clamp", "linear"}, "outside the grid").def("clamp")},
         .example = {{"row_breakpoints", "[0, 1]"}, {"col_breakpoints", "[0, 1, 2]"}, {"table", "[[0, 1, 2], [10, 11, 12]]"}},
         .factory = blk::factory<Table2d>()});
  r.add({.name = "rate.hold",
         .summary = "Zero-order hold between tasks of different rates (rate transition).",
         .doc = "y = u whenever the block's task runs; between runs the output keeps its value. Direct feedthrough. "
                "Put it in the slow task to sample a fast signal, or in the fast task to read a slow one. A "
                "connection between blocks of different tasks is allowed only through a rate.* block.",
         .reference = "Simulink Rate Transition block (zero-order hold)",
         .params = {int_param("width", "number of elements").def("1").at_least(1)},
         .example = {{"width", "2"}},
         .factory = blk::factory<Hold>()});
  r.add({.name = "rate.delay",
         .summary = "Unit delay between tasks of different rates (rate transition, no feedthrough).",
         .doc = "y = u of the block's previous run in its own task (y = initial before the first update); no direct "
                "feedthrough, so it also breaks loops. One delay of its task's period.",
         .reference = "Simulink Rate Transition block (unit delay)",
         .params = {int_param("width", "number of elements").def("1").at_least(1),
                    vector_param("initial", "1", "initial output (one value, or one per element)").def("0")},
         .example = {{"width", "2"}},
         .factory = blk::factory<RateDelay>()});
}

}  // namespace plcrt::basic
