// lqr.gain: solves the Riccati equation at compile time (and again when a weight is tuned, off
// the scan thread) and applies u = -K (x - x_ref) in the scan. Seed 002 §2.2, eqs (2.2.1)-(2.2.3).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

#include <Eigen/Dense>

#include "lqr.hpp"
#include "plcrt/blocks/math/riccati.hpp"

namespace plcrt::lqr {
namespace {

Eigen::MatrixXd to_eigen(const Matrix& m) {
  Eigen::MatrixXd e(m.rows, m.cols);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) e(r, c) = m(r, c);
  return e;
}

class LqrGain final : public Block {
 public:
  LqrGain(const ParamSet& p, const BlockContext& c, Diagnostics& d) : where_(blk::where(c)), block_mark_(c.mark) {
    for (const char* k : {"a", "b", "q", "r", "n"}) marks_[k] = p.mark(k);
    const std::string& dom = p.text("domain");
    A_ = to_eigen(p.mat("a"));
    B_ = to_eigen(p.mat("b"));
    if (dom == "continuous") {
      domain_ = math::RiccatiDomain::Continuous;
    } else {
      domain_ = math::RiccatiDomain::Discrete;
      if (dom == "zoh") {
        dt_ = p.real("dt") > 0 ? p.real("dt") : c.period;
        if (!(dt_ > 0)) {
          d.error(p.mark("dt"), where_ + ": domain 'zoh' needs a sample time; found dt = 0 and no task period");
          return;
        }
        if (A_.rows() == A_.cols() && B_.rows() == A_.rows() && A_.size() > 0 && B_.cols() > 0) {
          Eigen::MatrixXd Ad, Bd;
          math::discretize_zoh(A_, B_, dt_, Ad, Bd);
          A_ = Ad;
          B_ = Bd;
        }
      }
    }
    math::LqrProblem prob{A_, B_, to_eigen(p.mat("q")), to_eigen(p.mat("r")), Eigen::MatrixXd()};
    if (p.mat("n").data.size() > 0) prob.N = to_eigen(p.mat("n"));
    if (!solve(prob, d)) return;
    problem_ = prob;
    n_ = static_cast<int>(A_.rows());
    m_ = static_cast<int>(B_.cols());
    add_input("x", n_, "", "state x");
    if (p.boolean("reference")) add_input("x_ref", n_, "", "reference state: u = -K (x - x_ref)");
    add_output("u", m_, "", "control u = -K (x - x_ref)");
  }

  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    auto& out = y[0];
    if (!all_finite(u)) {
      for (int i = 0; i < m_; ++i) out[static_cast<std::size_t>(i)] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const bool ref = u.size() > 1;
    for (int i = 0; i < m_; ++i) {
      double s = 0;
      for (int j = 0; j < n_; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const double e = ref ? u[0][jj] - u[1][jj] : u[0][jj];
        s += K_(i, j) * e;
      }
      out[static_cast<std::size_t>(i)] = -s;
    }
    return BlockStatus::Ok;
  }

  std::vector<std::pair<std::string, std::string>> derived() const override {
    char buf[40];
    std::vector<std::pair<std::string, std::string>> out;
    out.emplace_back("K", math::matrix_text(sol_.K));
    out.emplace_back("P", math::matrix_text(sol_.P));
    out.emplace_back("closed_loop_eigenvalues", math::eigen_text(sol_.closed_loop));
    std::snprintf(buf, sizeof buf, "%.3g", sol_.residual);
    out.emplace_back("riccati_residual", buf);
    if (dt_ > 0) {
      out.emplace_back("A_d", math::matrix_text(A_));
      out.emplace_back("B_d", math::matrix_text(B_));
    }
    return out;
  }

 private:
  bool solve(const math::LqrProblem& prob, Diagnostics& d) {
    math::RiccatiSolution s;
    // solve_lqr balances the states first, so models in mixed SI units (Pa next to rad) solve.
    std::vector<math::RiccatiIssue> issues;
    if (!math::solve_lqr(prob, domain_, s, issues)) {
      for (const auto& is : issues) {
        const std::string key = is.matrix.empty() ? "" : std::string(1, static_cast<char>(std::tolower(is.matrix[0])));
        const SourceMark& mk = key.empty() || !marks_.count(key) ? block_mark_ : marks_.at(key);
        d.error(mk, where_ + ": " + is.message);
      }
      return false;
    }
    sol_ = s;
    // Eigen assigns in place when the size is unchanged (a tune keeps n and m), so the storage the
    // scan reads is never reallocated.
    K_ = s.K;
    return true;
  }

  std::string where_;
  SourceMark block_mark_;
  std::map<std::string, SourceMark> marks_;
  math::RiccatiDomain domain_ = math::RiccatiDomain::Continuous;
  double dt_ = 0;
  Eigen::MatrixXd A_, B_;
  math::LqrProblem problem_;
  math::RiccatiSolution sol_;
  Eigen::MatrixXd K_;
  int n_ = 0, m_ = 0;
};

}  // namespace

void register_lqr_gain(Registry& r) {
  r.add({.name = "lqr.gain",
         .summary = "LQR state feedback u = -K (x - x_ref), K from the algebraic Riccati equation.",
         .doc = "Solves at compile time, with SLICOT SB02OD, the continuous Riccati equation "
                "A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0 (domain: continuous; K = R^-1 (B'P + N')) or the "
                "discrete one A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0 (domain: discrete, A and B "
                "already discrete; domain: zoh, A and B continuous and discretised by zero-order hold over dt, or over "
                "the task period when dt = 0; K = (R + B'PB)^-1 (B'PA + N')), then refines P by Newton steps (Kleinman, "
                "Hewer: one Lyapunov solve each, SLICOT SB03MD) while the residual falls, so a tiny R in SI units is "
                "solved to rounding. Refuses at compile time, with the reason, "
                "a problem with no stabilizing solution: (A, B) not stabilizable or (Q - N R^-1 N', A - B R^-1 N') not "
                "detectable (PBH rank tests), Q not symmetric positive semidefinite, R not positive definite, sizes "
                "that do not match. In the scan: u = -K (x - x_ref) (x_ref only with reference: true). Q, R and N are "
                "tunable: a change solves the equation again off the scan thread; a weight that makes the problem "
                "unsolvable is rejected and the old gain kept. `plcrt inspect` shows K, P, the closed-loop "
                "eigenvalues (pairs [re, im]) and the relative Riccati residual. A NaN/Inf on an input gives u = 0 "
                "and the NonFiniteInput fault.",
         .reference = "seed 002 §2.2 eqs (2.2.1)-(2.2.3) (A'P in place of the extracted 'AP'); Anderson & Moore, "
                      "Optimal Control: Linear Quadratic Methods, ch. 3; SLICOT SB02OD, SB03MD; Kleinman, IEEE TAC 13 (1968); "
                      "Hewer, IEEE TAC 16 (1971)",
         .params = {matrix_param("a", "1", "system matrix A (n x n)"),
                    matrix_param("b", "1", "input matrix B (n x m)"),
                    matrix_param("q", "1", "state weight Q (n x n, symmetric positive semidefinite)").tune(),
                    matrix_param("r", "1", "input weight R (m x m, symmetric positive definite)").tune(),
                    matrix_param("n", "1", "cross weight N (n x m); [] for none").def("[]").tune(),
                    enum_param("domain", {"continuous", "discrete", "zoh"},
                               "continuous: CARE; discrete: DARE on the given A, B; zoh: discretise A, B, then DARE")
                        .def("continuous"),
                    real_param("dt", "s", "sample time for domain zoh; 0 = the block's task period").def("0").at_least(0),
                    bool_param("reference", "add an input x_ref and feed back x - x_ref").def("false")},
         .example = {{"a", "[[0, 1], [0, 0]]"}, {"b", "[[0], [1]]"}, {"q", "[[1, 0], [0, 1]]"}, {"r", "1"}},
         .factory = blk::factory<LqrGain>()});
}

}  // namespace plcrt::lqr
