// control.state_feedback: u = -K x, with an optional reference: a reference state (u = -K (x - x_ref))
// or a reference feed-forward through Nbar (u = -K x + Nbar r). Seed 002 eq (2.2.3) is the case
// without reference (three scaling blocks and a summator, Fig. 2).
#include <algorithm>

#include "lqr.hpp"

namespace plcrt::lqr {
namespace {

class StateFeedback final : public Block {
 public:
  StateFeedback(const ParamSet& p, const BlockContext& c, Diagnostics& d) : k_(p.mat("k")), nbar_(p.mat("nbar")) {
    const std::string& ref = p.text("reference");
    mode_ = ref == "state" ? Mode::State : ref == "nbar" ? Mode::Nbar : Mode::None;
    if (k_.data.empty()) {
      d.error(p.mark("k"), blk::where(c) + ": gain 'k' is empty; expected an m x n matrix (one row per input)");
      return;
    }
    const bool has_nbar = !nbar_.data.empty();
    if (mode_ == Mode::Nbar && !has_nbar)
      d.error(p.mark("nbar"), blk::where(c) + ": reference 'nbar' needs the matrix 'nbar' (m x p); found none");
    if (mode_ != Mode::Nbar && has_nbar)
      d.error(p.mark("nbar"), blk::where(c) + ": 'nbar' is given but reference is '" + ref +
                                  "'; set reference: nbar to use it, or leave nbar out");
    if (mode_ == Mode::Nbar && has_nbar && nbar_.rows != k_.rows)
      d.error(p.mark("nbar"), blk::where(c) + ": 'nbar' has " + std::to_string(nbar_.rows) + " rows; expected " +
                                  std::to_string(k_.rows) + " like k (one per input)");
    add_input("x", k_.cols, "", "state x");
    if (mode_ == Mode::State) add_input("x_ref", k_.cols, "", "reference state");
    if (mode_ == Mode::Nbar && has_nbar) add_input("r", nbar_.cols, "", "reference r, fed forward through Nbar");
    add_output("u", k_.rows, "", "control");
  }

  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    auto& out = y[0];
    if (!all_finite(u)) {
      for (auto& v : out) v = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    for (int i = 0; i < k_.rows; ++i) {
      double s = 0;
      for (int j = 0; j < k_.cols; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        s -= k_(i, j) * (mode_ == Mode::State ? u[0][jj] - u[1][jj] : u[0][jj]);
      }
      if (mode_ == Mode::Nbar)
        for (int j = 0; j < nbar_.cols; ++j) s += nbar_(i, j) * u[1][static_cast<std::size_t>(j)];
      out[static_cast<std::size_t>(i)] = s;
    }
    return BlockStatus::Ok;
  }

 private:
  enum class Mode { None, State, Nbar };
  Matrix k_, nbar_;
  Mode mode_ = Mode::None;
};

}  // namespace

void register_state_feedback(Registry& r) {
  r.add({.name = "control.state_feedback",
         .summary = "State feedback u = -K x, optionally with a reference state or an Nbar feed-forward.",
         .doc = "reference: none gives u = -K x (seed 002 eq (2.2.3)); reference: state adds an input x_ref and gives "
                "u = -K (x - x_ref); reference: nbar adds an input r and gives u = -K x + Nbar r (Nbar m x p, e.g. "
                "Nbar = -(C (A - BK)^-1 B)^-1 for unit DC gain of a continuous loop y = Cx). K (m x n) and Nbar are "
                "tunable with the same shape. A NaN/Inf on an input gives u = 0 and the NonFiniteInput fault.",
         .reference = "seed 002 §2.2 eq (2.2.3), Fig. 2; Franklin, Powell, Emami-Naeini, Feedback Control of Dynamic "
                      "Systems, §7.9 (reference input with Nbar)",
         .params = {matrix_param("k", "1", "gain K (m x n): one row per control input").tune(),
                    enum_param("reference", {"none", "state", "nbar"}, "how a reference enters").def("none"),
                    matrix_param("nbar", "1", "feed-forward Nbar (m x p) for reference: nbar; [] otherwise")
                        .def("[]")
                        .tune()},
         .example = {{"k", "[[1, 1.7320508075688772]]"}, {"reference", "nbar"}, {"nbar", "[[1]]"}},
         .factory = blk::factory<StateFeedback>()});
}

}  // namespace plcrt::lqr
