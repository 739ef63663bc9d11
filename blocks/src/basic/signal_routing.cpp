// Routing and logic: signal.mux, signal.demux, signal.selector, logic.switch,
// logic.compare_hysteresis.
#include <cmath>

#include "basic.hpp"

namespace plcrt::basic {
namespace {

using std::size_t;
inline size_t us(int i) { return static_cast<size_t>(i); }

// Reads a vector parameter of whole numbers >= lo, reporting every bad element with its index.
std::vector<int> whole_numbers(const ParamSet& p, const std::string& name, int lo, const BlockContext& c,
                               Diagnostics& d) {
  std::vector<int> out;
  const auto& v = p.vec(name);
  if (v.empty()) d.error(p.mark(name), blk::where(c) + ": '" + name + "' is empty; expected at least one entry");
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] != std::floor(v[i]) || v[i] < lo || v[i] > 1e6) {
      d.error(p.mark(name), blk::where(c) + ": '" + name + "' element " + std::to_string(i) + " is " +
                                std::to_string(v[i]) + "; expected a whole number >= " + std::to_string(lo));
      continue;
    }
    out.push_back(static_cast<int>(v[i]));
  }
  return out;
}

// y = [u1; u2; ...].
class Mux final : public Block {
 public:
  Mux(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    sizes_ = whole_numbers(p, "sizes", 1, c, d);
    int total = 0;
    for (size_t i = 0; i < sizes_.size(); ++i) {
      add_input("u" + std::to_string(i + 1), sizes_[i]);
      total += sizes_[i];
    }
    add_output("y", total > 0 ? total : 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    double* out = y[0].data();
    for (size_t i = 0, n = sizes_.size(); i < n; ++i) {
      const double* in = u[i].data();
      for (size_t e = 0, m = us(sizes_[i]); e < m; ++e) *out++ = in[e];
    }
    return BlockStatus::Ok;
  }

 private:
  std::vector<int> sizes_;
};

// [y1; y2; ...] = u.
class Demux final : public Block {
 public:
  Demux(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    sizes_ = whole_numbers(p, "sizes", 1, c, d);
    int total = 0;
    for (size_t i = 0; i < sizes_.size(); ++i) {
      add_output("y" + std::to_string(i + 1), sizes_[i]);
      total += sizes_[i];
    }
    add_input("u", total > 0 ? total : 1);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    const double* in = u[0].data();
    for (size_t i = 0, n = sizes_.size(); i < n; ++i) {
      double* out = y[i].data();
      for (size_t e = 0, m = us(sizes_[i]); e < m; ++e) out[e] = *in++;
    }
    return BlockStatus::Ok;
  }

 private:
  std::vector<int> sizes_;
};

// y_j = u[indices_j], 0-based; an index may repeat.
class Selector final : public Block {
 public:
  Selector(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    const int width = static_cast<int>(p.integer("width"));
    idx_ = whole_numbers(p, "indices", 0, c, d);
    for (size_t j = 0; j < idx_.size(); ++j)
      if (idx_[j] >= width)
        d.error(p.mark("indices"), blk::where(c) + ": 'indices' element " + std::to_string(j) + " is " +
                                       std::to_string(idx_[j]) + "; expected 0 .. " + std::to_string(width - 1) +
                                       " (0-based, input width " + std::to_string(width) + ")");
    add_input("u", width);
    add_output("y", idx_.empty() ? 1 : static_cast<int>(idx_.size()));
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    const double* in = u[0].data();
    double* out = y[0].data();
    const int* idx = idx_.data();
    for (size_t j = 0, n = idx_.size(); j < n; ++j) out[j] = in[us(idx[j])];
    return BlockStatus::Ok;
  }

 private:
  std::vector<int> idx_;
};

// y = on_true if control > threshold (or >=, or != 0) else on_false. Simulink Switch, with the
// ports named instead of numbered.
class Switch final : public Block {
 public:
  enum class Crit { Greater, GreaterEqual, NonZero };
  Switch(const ParamSet& p, const BlockContext&, Diagnostics&)
      : width_(static_cast<int>(p.integer("width"))), thr_(p.real("threshold")) {
    const std::string& cr = p.text("criterion");
    crit_ = cr == "greater" ? Crit::Greater : cr == "greater_equal" ? Crit::GreaterEqual : Crit::NonZero;
    add_input("on_true", width_);
    add_input("control", 1);
    add_input("on_false", width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    // Every input is checked, the unselected one too: a NaN anywhere in a controller is a fault.
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    const double c = u[1][0];
    const bool on = crit_ == Crit::Greater ? c > thr_ : crit_ == Crit::GreaterEqual ? c >= thr_ : c != 0.0;
    const auto& src = on ? u[0] : u[2];
    for (int e = 0; e < width_; ++e) y[0][us(e)] = src[us(e)];
    return BlockStatus::Ok;
  }

 private:
  int width_;
  double thr_;
  Crit crit_ = Crit::Greater;
};

// Schmitt trigger: y_k = 1 if u_k > high, 0 if u_k < low, y_{k-1} otherwise; y_{-1} = initial.
class CompareHysteresis final : public Block {
 public:
  CompareHysteresis(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : width_(static_cast<int>(p.integer("width"))), lo_(p.real("low")), hi_(p.real("high")),
        init_(p.boolean("initial") ? 1.0 : 0.0) {
    if (!(lo_ < hi_))
      d.error(p.mark("low"), blk::where(c) + ": 'low' (" + std::to_string(lo_) + ") must be below 'high' (" +
                                 std::to_string(hi_) + "); the band between them is the hysteresis");
    add_input("u", width_);
    add_output("y", width_);
    declare_state({{"y_prev", width_}});
  }
  void initialize(State s) const override { std::fill(s.x.begin(), s.x.end(), init_); }
  BlockStatus output(const ScanInfo&, In u, ConstState x, Out y, std::span<double>) const override {
    if (!all_finite(u)) return BlockStatus::NonFiniteInput;
    for (int e = 0; e < width_; ++e) y[0][us(e)] = next(u[0][us(e)], x.x[us(e)]);
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    if (!all_finite(u)) return;
    for (int e = 0; e < width_; ++e) x.x[us(e)] = next(u[0][us(e)], x.x[us(e)]);
  }

 private:
  double next(double u, double prev) const { return u > hi_ ? 1.0 : (u < lo_ ? 0.0 : prev); }
  int width_;
  double lo_, hi_, init_;
};

}  // namespace

void register_signal_routing(Registry& r) {
  r.add({.name = "signal.mux",
         .summary = "Concatenates n inputs of given sizes into one vector.",
         .doc = "Inputs u1..un of sizes[0..n-1] elements; y = [u1; u2; ...] of sum(sizes) elements.",
         .reference = "Simulink Mux block",
         .params = {vector_param("sizes", "1", "size of each input (whole numbers >= 1)").def("[1, 1]")},
         .example = {{"sizes", "[2, 1]"}},
         .factory = blk::factory<Mux>()});
  r.add({.name = "signal.demux",
         .summary = "Splits one vector into n outputs of given sizes.",
         .doc = "Input u of sum(sizes) elements; outputs y1..yn, y_i = the next sizes[i-1] elements of u, in order.",
         .reference = "Simulink Demux block",
         .params = {vector_param("sizes", "1", "size of each output (whole numbers >= 1)").def("[1, 1]")},
         .example = {{"sizes", "[1, 2]"}},
         .factory = blk::factory<Demux>()});
  r.add({.name = "signal.selector",
         .summary = "Picks elements of a vector by 0-based index.",
         .doc = "y_j = u[indices[j]], indices 0-based, each < width; an index may repeat or appear out of order.",
         .reference = "Simulink Selector block (zero-based indexing)",
         .params = {int_param("width", "number of elements of u").at_least(1),
                    vector_param("indices", "1", "0-based indices into u")},
         .example = {{"width", "4"}, {"indices", "[3, 0]"}},
         .factory = blk::factory<Selector>()});
  r.add({.name = "logic.switch",
         .summary = "y = on_true if control passes the threshold, else on_false.",
         .doc = "Inputs on_true (width), control (1), on_false (width). criterion greater: control > threshold; "
                "greater_equal: control >= threshold; nonzero: control != 0 (threshold unused). Simulink's input "
                "order u1, u2, u3 = on_true, control, on_false. A non-finite value on any input (also the unselected "
                "one) raises NonFiniteInput. threshold is tunable.",
         .reference = "Simulink Switch block",
         .params = {real_param("threshold", "1", "threshold on `control`").def("0.5").tune(),
                    enum_param("criterion", {"greater", "greater_equal", "nonzero"}, "pass criterion").def("greater"),
                    int_param("width", "width of on_true, on_false and y").def("1").at_least(1)},
         .example = {{"threshold", "0.5"}, {"width", "2"}},
         .factory = blk::factory<Switch>()});
  r.add({.name = "logic.compare_hysteresis",
         .summary = "Schmitt trigger: 1 once u rises above `high`, 0 once it falls below `low`.",
         .doc = "y_k = 1 if u_k > high; 0 if u_k < low; else y_{k-1} (y_{-1} = initial). Element-wise, low < high. "
                "Direct feedthrough; the previous output is the state.",
         .reference = "Simulink Relay block (switch-on point high, switch-off point low, outputs 1/0)",
         .params = {real_param("high", "1", "switch-on threshold"), real_param("low", "1", "switch-off threshold"),
                    bool_param("initial", "output before the first scan (true = 1)").def("false"),
                    int_param("width", "number of elements").def("1").at_least(1)},
         .example = {{"high", "1"}, {"low", "-1"}},
         .factory = blk::factory<CompareHysteresis>()});
}

}  // namespace plcrt::basic
