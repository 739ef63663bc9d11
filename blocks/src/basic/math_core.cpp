// math.constant, math.gain, math.sum: the exemplars of the block pattern used across the library.
#include <cmath>

#include "basic.hpp"

namespace plcrt::basic {
namespace {

class Constant final : public Block {
 public:
  Constant(const ParamSet& p, const BlockContext&, Diagnostics&) : value_(p.vec("value")) {
    add_output("y", static_cast<int>(value_.size()));
  }
  BlockStatus output(const ScanInfo&, In, ConstState, Out y, std::span<double>) const override {
    double* out = y[0].data();
    const double* v = value_.data();
    for (std::size_t i = 0, n = value_.size(); i < n; ++i) out[i] = v[i];
    return BlockStatus::Ok;
  }

 private:
  std::vector<double> value_;
};

// y = K u. K scalar (with `width`), a vector (element-wise) or a matrix (y = K u, sizes from K).
class Gain final : public Block {
 public:
  Gain(const ParamSet& p, const BlockContext& c, Diagnostics& d) : k_(p.mat("k")) {
    const int width = static_cast<int>(p.integer("width"));
    if (k_.rows == 1 && k_.cols == 1) {
      mode_ = Mode::Scalar;
      n_in_ = n_out_ = width;
    } else if (k_.rows == 1 && p.text("mode") == "elementwise") {
      mode_ = Mode::Elementwise;
      n_in_ = n_out_ = k_.cols;
    } else {
      mode_ = Mode::Matrix;
      n_in_ = k_.cols;
      n_out_ = k_.rows;
    }
    if (mode_ != Mode::Scalar && p.integer("width") != 1 && p.integer("width") != n_in_)
      d.error(p.mark("width"), blk::where(c) + ": 'width' " + std::to_string(width) + " does not match gain k with " +
                                   std::to_string(n_in_) + " columns; leave width out for a vector or matrix gain");
    add_input("u", n_in_);
    add_output("y", n_out_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    const double* in = u[0].data();
    double* out = y[0].data();
    const double* k = k_.data.data();
    const auto n_in = static_cast<std::size_t>(n_in_), n_out = static_cast<std::size_t>(n_out_);
    switch (mode_) {
      case Mode::Scalar: {
        const double k0 = k[0];
        for (std::size_t i = 0; i < n_in; ++i) out[i] = k0 * in[i];
        break;
      }
      case Mode::Elementwise:
        for (std::size_t i = 0; i < n_in; ++i) out[i] = k[i] * in[i];
        break;
      case Mode::Matrix:
        // Each row summed from 0 in column order, as ever; three columns (the 3-axis
        // transforms) read u once for all rows.
        if (n_in == 3) {
          const double u0 = in[0], u1 = in[1], u2 = in[2];
          for (std::size_t r = 0; r < n_out; ++r, k += 3) {
            double s = 0;
            s += k[0] * u0;
            s += k[1] * u1;
            s += k[2] * u2;
            out[r] = s;
          }
          break;
        }
        for (std::size_t r = 0; r < n_out; ++r, k += n_in) {
          double s = 0;
          for (std::size_t cc = 0; cc < n_in; ++cc) s += k[cc] * in[cc];
          out[r] = s;
        }
        break;
    }
    return BlockStatus::Ok;
  }

 private:
  enum class Mode { Scalar, Elementwise, Matrix };
  Matrix k_;
  Mode mode_ = Mode::Scalar;
  int n_in_ = 1, n_out_ = 1;
};

// y = sum_i s_i u_i, signs from a string like "+-+".
class Sum final : public Block {
 public:
  Sum(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    const std::string& s = p.text("signs");
    if (s.empty()) d.error(p.mark("signs"), blk::where(c) + ": 'signs' is empty; expected one '+' or '-' per input, like \"+-\"");
    for (char ch : s) {
      if (ch != '+' && ch != '-') {
        d.error(p.mark("signs"), blk::where(c) + ": 'signs' may hold only '+' and '-', found '" + std::string(1, ch) + "'");
        return;
      }
      signs_.push_back(ch == '+' ? 1.0 : -1.0);
    }
    width_ = static_cast<int>(p.integer("width"));
    for (std::size_t i = 0; i < signs_.size(); ++i) add_input("u" + std::to_string(i + 1), width_);
    add_output("y", width_);
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    // Each element summed from 0 in input order (so that -0 - +0 still gives +0). Two and three
    // inputs, the usual counts, without the loop over the inputs.
    double* out = y[0].data();
    const double* sg = signs_.data();
    const auto w = static_cast<std::size_t>(width_);
    switch (signs_.size()) {
      case 2: {
        const double s0 = sg[0], s1 = sg[1];
        const double *a = u[0].data(), *b = u[1].data();
        for (std::size_t e = 0; e < w; ++e) {
          double acc = 0;
          acc += s0 * a[e];
          acc += s1 * b[e];
          out[e] = acc;
        }
        break;
      }
      case 3: {
        const double s0 = sg[0], s1 = sg[1], s2 = sg[2];
        const double *a = u[0].data(), *b = u[1].data(), *c = u[2].data();
        for (std::size_t e = 0; e < w; ++e) {
          double acc = 0;
          acc += s0 * a[e];
          acc += s1 * b[e];
          acc += s2 * c[e];
          out[e] = acc;
        }
        break;
      }
      default:
        for (std::size_t e = 0; e < w; ++e) {
          double acc = 0;
          for (std::size_t i = 0; i < signs_.size(); ++i) acc += sg[i] * u[i][e];
          out[e] = acc;
        }
    }
    return BlockStatus::Ok;
  }

 private:
  std::vector<double> signs_;
  int width_ = 1;
};

}  // namespace

void register_math_core(Registry& r) {
  r.add({.name = "math.constant",
         .summary = "A constant value (scalar or vector).",
         .doc = "y = value. Tunable: the value may change while running (same size).",
         .reference = "-",
         .params = {vector_param("value", "any", "the value; its length sets the width").tune()},
         .example = {{"value", "[1, 2]"}},
         .factory = blk::factory<Constant>()});
  r.add({.name = "math.gain",
         .summary = "y = k u with a scalar, element-wise vector or matrix gain.",
         .doc = "A scalar k multiplies every element of u (width elements). A matrix k (list of rows) gives "
                "y = k u with u of k's column count and y of its row count. A single row with mode: elementwise "
                "multiplies element by element.",
         .reference = "-",
         .params = {matrix_param("k", "1", "gain: number, row, or matrix (list of rows)").tune(),
                    int_param("width", "width of u and y for a scalar gain").def("1").at_least(1),
                    enum_param("mode", {"matrix", "elementwise"}, "how a single-row k applies").def("matrix")},
         .example = {{"k", "[[1, 2], [3, 4]]"}},
         .factory = blk::factory<Gain>()});
  r.add({.name = "math.sum",
         .summary = "Signed sum of its inputs: y = s1 u1 + s2 u2 + ...",
         .doc = "One input per character of `signs` ('+' or '-'), named u1, u2, ...; all of `width` elements.",
         .reference = "-",
         .params = {string_param("signs", "one '+' or '-' per input").def("++"),
                    int_param("width", "width of every input and of y").def("1").at_least(1)},
         .example = {{"signs", "+-"}},
         .factory = blk::factory<Sum>()});
}

}  // namespace plcrt::basic
