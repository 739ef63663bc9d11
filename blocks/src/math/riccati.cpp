// Riccati/LQR: input checks, PBH tests, SLICOT SB02OD call, gain and residual (see riccati.hpp).
#include "plcrt/blocks/math/riccati.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include <unsupported/Eigen/MatrixFunctions>

// SLICOT (Fortran 77, column-major, by reference; gfortran appends the hidden lengths of the
// CHARACTER arguments as size_t after the declared ones).
extern "C" void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl,
                        const char* sort, const int* n, const int* m, const int* p, const double* a, const int* lda,
                        const double* b, const int* ldb, const double* q, const int* ldq, const double* r,
                        const int* ldr, const double* l, const int* ldl, double* rcond, double* x, const int* ldx,
                        double* alfar, double* alfai, double* beta, double* s, const int* lds, double* t,
                        const int* ldt, double* u, const int* ldu, const double* tol, int* iwork, double* dwork,
                        const int* ldwork, int* bwork, int* info, std::size_t, std::size_t, std::size_t,
                        std::size_t, std::size_t, std::size_t);
// SB03MD: op(A)' X + X op(A) = scale C (DICO 'C') or op(A)' X op(A) - X = scale C ('D').
extern "C" void sb03md_(const char* dico, const char* job, const char* fact, const char* trana, const int* n, double* a,
                        const int* lda, double* u, const int* ldu, double* c, const int* ldc, double* scale, double* sep,
                        double* ferr, double* wr, double* wi, int* iwork, double* dwork, const int* ldwork, int* info,
                        std::size_t, std::size_t, std::size_t, std::size_t);

namespace plcrt::math {
namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string cnum(std::complex<double> z) {
  if (z.imag() == 0.0) return num(z.real());
  return num(z.real()) + (z.imag() < 0 ? " - " : " + ") + num(std::abs(z.imag())) + "i";
}
std::string dims(const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + "x" + std::to_string(m.cols()); }

bool unstable(std::complex<double> lambda, RiccatiDomain d, double scale) {
  // A small margin so that an eigenvalue on the boundary computed as -1e-17 still counts.
  const double tol = 1e-10 * std::max(1.0, scale);
  if (d == RiccatiDomain::Continuous) return lambda.real() >= -tol;
  return std::abs(lambda) >= 1.0 - 1e-10;
}

// Smallest singular value of M relative to the largest (or to 1 when M is tiny): the rank test.
bool rank_deficient(const Eigen::MatrixXcd& M, int n) {
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
  const auto& s = svd.singularValues();
  if (s.size() < n) return true;
  const double smax = std::max(1.0, s(0));
  return s(n - 1) <= 1e-9 * smax;
}

// Symmetric to rounding relative to the matrix's own size: a weight in small SI units (R = 1e-14)
// is judged on its own scale, not against 1.
bool symmetric(const Eigen::MatrixXd& m) {
  const double scale = m.size() ? m.cwiseAbs().maxCoeff() : 0.0;
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale;
}

Eigen::VectorXcd sorted(Eigen::VectorXcd v) {
  std::sort(v.data(), v.data() + v.size(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return v;
}

bool has_n(const LqrProblem& p) { return p.N.size() != 0; }

}  // namespace

std::vector<RiccatiIssue> check_lqr_shape(const LqrProblem& p) {
  std::vector<RiccatiIssue> out;
  const auto n = p.A.rows(), m = p.B.cols();
  if (p.A.rows() == 0 || p.A.rows() != p.A.cols())
    out.push_back({"A", "A is " + dims(p.A) + "; expected a square n x n matrix with n >= 1"});
  if (p.B.rows() != n || m == 0)
    out.push_back({"B", "B is " + dims(p.B) + "; expected " + std::to_string(n) + " x m with m >= 1 (as many rows as A)"});
  if (p.Q.rows() != n || p.Q.cols() != n) {
    out.push_back({"Q", "Q is " + dims(p.Q) + "; expected " + std::to_string(n) + "x" + std::to_string(n) + " like A"});
  } else if (!symmetric(p.Q)) {
    out.push_back({"Q", "Q is not symmetric (max |Q - Q'| = " + num((p.Q - p.Q.transpose()).cwiseAbs().maxCoeff()) +
                            "); expected a symmetric positive semidefinite matrix"});
  }
  bool r_ok = false;
  if (p.R.rows() != m || p.R.cols() != m) {
    out.push_back({"R", "R is " + dims(p.R) + "; expected " + std::to_string(m) + "x" + std::to_string(m) +
                            " (one row and column per input, the columns of B)"});
  } else if (!symmetric(p.R)) {
    out.push_back({"R", "R is not symmetric; expected a symmetric positive definite matrix"});
  } else {
    // Definiteness is the sign of the smallest eigenvalue; its size only matters relative to the
    // largest (the units of R are the user's: 1e-14 in SI is as good as 1). Conditioning: K
    // solves with R (plus B'PB), and a condition number past 1/(1e4 eps) ~ 4.5e11 leaves fewer
    // than 4 correct digits in the gain, so R is refused as numerically singular then.
    const Eigen::VectorXd ev = symmetric_eigenvalues(p.R);
    const double lo = ev.minCoeff(), hi = ev.maxCoeff();
    const double max_cond = 1.0 / (1e4 * std::numeric_limits<double>::epsilon());
    if (!(lo > 0))
      out.push_back({"R", "R is not positive definite (smallest eigenvalue " + num(lo) +
                              "); expected a symmetric positive definite matrix"});
    else if (!(hi / lo <= max_cond))
      out.push_back({"R", "R is numerically singular: its eigenvalues span " + num(lo) + " to " + num(hi) +
                              " (condition number " + num(hi / lo) + ", relative to its largest eigenvalue; at most " +
                              num(max_cond) + " is accepted); expected a well-conditioned positive definite matrix"});
    else
      r_ok = true;
  }
  if (has_n(p) && (p.N.rows() != n || p.N.cols() != m))
    out.push_back({"N", "N is " + dims(p.N) + "; expected " + std::to_string(n) + "x" + std::to_string(m) + " like B"});
  if (out.empty() && r_ok) {
    // The cost is convex in (x, u) only if [[Q, N], [N', R]] >= 0, i.e. Q - N R^-1 N' >= 0.
    Eigen::MatrixXd Qbar = p.Q;
    if (has_n(p)) Qbar -= p.N * p.R.llt().solve(p.N.transpose());
    const double lo = symmetric_eigenvalues(0.5 * (Qbar + Qbar.transpose())).minCoeff();
    // Relative to the cost's own scale, as for R.
    double scale = p.Q.cwiseAbs().maxCoeff();
    if (has_n(p)) scale = std::max(scale, (p.Q - Qbar).cwiseAbs().maxCoeff());
    if (lo < -1e-10 * scale)
      out.push_back({has_n(p) ? "N" : "Q", std::string(has_n(p) ? "Q - N R^-1 N'" : "Q") +
                                               " is not positive semidefinite (smallest eigenvalue " + num(lo) +
                                               "); expected the cost weight to be positive semidefinite"});
  }
  return out;
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return es.eigenvalues();
}

Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

std::string check_stabilizable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, RiccatiDomain d) {
  const auto n = static_cast<int>(A.rows());
  const double scale = A.cwiseAbs().maxCoeff();
  const Eigen::VectorXcd ev = sorted(eigenvalues(A));
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    if (!unstable(ev(i), d, scale)) continue;
    Eigen::MatrixXcd M(n, n + B.cols());
    M.leftCols(n) = A.cast<std::complex<double>>() - ev(i) * Eigen::MatrixXcd::Identity(n, n);
    M.rightCols(B.cols()) = B.cast<std::complex<double>>();
    if (rank_deficient(M, n))
      return "the pair (A, B) is not stabilizable: the eigenvalue " + cnum(ev(i)) + " of A is " +
             (d == RiccatiDomain::Continuous ? "not in the open left half-plane" : "not inside the unit circle") +
             " and not controllable (PBH: rank [A - lambda I, B] < " + std::to_string(n) +
             "); no feedback u = -Kx can stabilize it";
  }
  return {};
}

std::string check_detectable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Qbar, RiccatiDomain d) {
  const auto n = static_cast<int>(A.rows());
  const double scale = A.cwiseAbs().maxCoeff();
  const Eigen::VectorXcd ev = sorted(eigenvalues(A));
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    if (!unstable(ev(i), d, scale)) continue;
    Eigen::MatrixXcd M(2 * n, n);
    M.topRows(n) = A.cast<std::complex<double>>() - ev(i) * Eigen::MatrixXcd::Identity(n, n);
    M.bottomRows(n) = Qbar.cast<std::complex<double>>();
    if (rank_deficient(M, n))
      return "the pair (Q, A) is not detectable: the eigenvalue " + cnum(ev(i)) + " of A" +
             " is not stable and not seen by the state weight Q (PBH: rank [A - lambda I; Q] < " + std::to_string(n) +
             "); weight that mode in Q so that a stabilizing solution exists";
  }
  return {};
}

double riccati_residual(const LqrProblem& p, RiccatiDomain d, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd Nm = has_n(p) ? p.N : Eigen::MatrixXd::Zero(p.A.rows(), p.B.cols());
  Eigen::MatrixXd t1, t2, t3;
  if (d == RiccatiDomain::Continuous) {
    t1 = p.A.transpose() * P;
    t2 = P * p.A;
    const Eigen::MatrixXd g = P * p.B + Nm;
    t3 = g * p.R.llt().solve(g.transpose());
  } else {
    t1 = p.A.transpose() * P * p.A;
    t2 = -P;
    const Eigen::MatrixXd g = p.A.transpose() * P * p.B + Nm;
    const Eigen::MatrixXd s = p.R + p.B.transpose() * P * p.B;
    t3 = g * s.ldlt().solve(g.transpose());
  }
  const Eigen::MatrixXd res = t1 + t2 - t3 + p.Q;
  const double den = t1.norm() + t2.norm() + t3.norm() + p.Q.norm();
  return den > 0 ? res.norm() / den : res.norm();
}

namespace {

// Diagonal state scaling x = D z for a well-conditioned solve. A model in mixed SI units (seed
// 002 eq 2.1.2 with the pressure in Pa: a13 ~ 4e-5, a31 ~ 6e5, B ~ 3e6) has entries 11 decades
// apart; the PBH rank tests, whose tolerance is relative to the largest singular value, then
// called that stabilizable pair not stabilizable. D follows SciPy's solve_continuous_are /
// solve_discrete_are (balanced=True; Benner 1998): balance |.| of the extended pencil matrix
// [[A, 0, B], [Q, A', N], [N', B', R]] (diagonal ignored) with the EISPACK balanc iteration in
// powers of 2 (no permutations), then D_i = 2^round((log2 d_i - log2 d_(n+i)) / 2), the nearest
// symplectic scaling diag(D, D^-1). Powers of 2 make the scaling exact in floating point. The
// problem is solved in z and transformed back: A_z = D^-1 A D, B_z = D^-1 B, Q_z = D Q D,
// N_z = D N; P = D^-1 P_z D^-1, K = K_z D^-1 (closed-loop eigenvalues are those of a similar matrix).
Eigen::VectorXd balance_powers_of_two(Eigen::MatrixXd M) {
  const Eigen::Index n = M.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  M = M.cwiseAbs();
  M.diagonal().setZero();
  bool changed = true;
  for (int sweep = 0; changed && sweep < 200; ++sweep) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = M.col(i).sum(), r = M.row(i).sum();
      if (!(c > 0) || !(r > 0)) continue;  // a decoupled row or column: leave it alone
      double f = 1, cc = c;
      while (cc < r / 2) {
        f *= 2;
        cc *= 4;
      }
      while (cc >= 2 * r) {
        f /= 2;
        cc /= 4;
      }
      if (c * f + r / f < 0.95 * (c + r)) {
        changed = true;
        d(i) *= f;
        M.row(i) /= f;
        M.col(i) *= f;
      }
    }
  }
  return d;
}

Eigen::VectorXd balancing_scale(const LqrProblem& p) {
  const Eigen::Index n = p.A.rows(), m = p.B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n + m, 2 * n + m);
  M.block(0, 0, n, n) = p.A;
  M.block(0, 2 * n, n, m) = p.B;
  M.block(n, 0, n, n) = p.Q;
  M.block(n, n, n, n) = p.A.transpose();
  M.block(2 * n, n, m, n) = p.B.transpose();
  M.block(2 * n, 2 * n, m, m) = p.R;
  if (p.N.size() > 0) {
    M.block(n, 2 * n, n, m) = p.N;
    M.block(2 * n, 0, m, n) = p.N.transpose();
  }
  Eigen::VectorXd D = Eigen::VectorXd::Ones(n);
  if (!M.allFinite()) return D;
  const Eigen::VectorXd d = balance_powers_of_two(M);
  for (Eigen::Index i = 0; i < n; ++i) D(i) = std::exp2(std::round(0.5 * (std::log2(d(i)) - std::log2(d(n + i)))));
  return D;
}

LqrProblem scaled(const LqrProblem& p, const Eigen::VectorXd& d) {
  const Eigen::VectorXd inv = d.cwiseInverse();
  LqrProblem z = p;
  z.A = inv.asDiagonal() * p.A * d.asDiagonal();
  z.B = inv.asDiagonal() * p.B;
  z.Q = d.asDiagonal() * p.Q * d.asDiagonal();
  if (p.N.size() > 0) z.N = d.asDiagonal() * p.N;
  return z;
}

// One Lyapunov solve by SLICOT SB03MD (Bartels-Stewart): Ac' X + X Ac = -C (continuous) or
// Ac' X Ac - X = -C (discrete). False when it fails or scales the solution (near-singular).
bool lyapunov(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& C, RiccatiDomain d, Eigen::MatrixXd& X) {
  const int n = static_cast<int>(Ac.rows());
  Eigen::MatrixXd a = Ac, u(n, n);
  X = -C;
  Eigen::VectorXd wr(n), wi(n);
  std::vector<int> iwork(static_cast<std::size_t>(n * n));
  const int ldwork = std::max(1, 2 * n * n + 3 * n) * 2;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  double scale = 1, sep = 0, ferr = 0;
  int info = 0;
  const char dico = d == RiccatiDomain::Continuous ? 'C' : 'D';
  sb03md_(&dico, "X", "N", "N", &n, a.data(), &n, u.data(), &n, X.data(), &n, &scale, &sep, &ferr, wr.data(), wi.data(),
          iwork.data(), dwork.data(), &ldwork, &info, 1, 1, 1, 1);
  if (info != 0 || scale != 1.0 || !X.allFinite()) return false;
  X = 0.5 * (X + X.transpose());
  return true;
}

// Newton refinement of a Riccati solution (Kleinman 1968 for the CARE, Hewer 1971 for the
// DARE): from a stabilizing P, K = R^-1 B'P (continuous) or (R + B'PB)^-1 B'PA (discrete),
// Ac = A - BK, and the next P solves the Lyapunov equation of the closed loop with the weight
// Q + K'RK. Each step converges quadratically from the Schur solution; steps are kept only
// while the residual falls. Why: SB02OD's Schur method loses digits when R is tiny beside
// B'PB or Q (R = 1e-14 on a double integrator: a relative residual of 3e-4, K 4e-4 off the
// analytic 1e7); two Newton steps bring it to rounding. Here A and Q are the problem without
// a cross term (Abar, Qbar).
Eigen::MatrixXd refine(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                       RiccatiDomain d, Eigen::MatrixXd P) {
  const LqrProblem prob{A, B, Q, R, {}};
  double res = riccati_residual(prob, d, P);
  for (int step = 0; step < 8 && res > 1e-15; ++step) {
    Eigen::MatrixXd K;
    if (d == RiccatiDomain::Continuous) K = R.llt().solve(B.transpose() * P);
    else K = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
    const Eigen::MatrixXd Ac = A - B * K;
    Eigen::MatrixXd next;
    if (!lyapunov(Ac, Q + K.transpose() * R * K, d, next)) break;
    const double r = riccati_residual(prob, d, next);
    if (!(r < res)) break;
    P = std::move(next);
    res = r;
  }
  return P;
}

// SB02OD on the problem as given (no scaling); solve_lqr below wraps it in the balancing.
bool solve_lqr_unbalanced(const LqrProblem& p, RiccatiDomain d, RiccatiSolution& out, std::vector<RiccatiIssue>& issues) {
  issues = check_lqr_shape(p);
  if (!issues.empty()) return false;
  const int n = static_cast<int>(p.A.rows()), m = static_cast<int>(p.B.cols());
  Eigen::MatrixXd Nm = has_n(p) ? p.N : Eigen::MatrixXd::Zero(n, m);
  // With a cross term the problem is the one without it for Abar = A - B R^-1 N' and
  // Qbar = Q - N R^-1 N' (complete the square in u); stabilizability is unchanged by that state
  // feedback, detectability is that of (Qbar, Abar).
  const Eigen::MatrixXd RinvNt = p.R.llt().solve(Nm.transpose());
  const Eigen::MatrixXd Abar = p.A - p.B * RinvNt;
  const Eigen::MatrixXd Qbar = p.Q - Nm * RinvNt;
  if (std::string s = check_stabilizable(p.A, p.B, d); !s.empty()) issues.push_back({"", s});
  if (std::string s = check_detectable(Abar, 0.5 * (Qbar + Qbar.transpose()), d); !s.empty()) issues.push_back({"", s});
  if (!issues.empty()) return false;

  // SB02OD, JOBB = 'B' (B and R given), FACT = 'N' (Q and R given), UPLO = 'U', JOBL = 'N'/'Z',
  // SORT = 'S' (stable eigenvalues first). Workspace sizes from the routine's documentation.
  const int nn = 2 * n + m, n2 = 2 * n;
  Eigen::MatrixXd A = p.A, B = p.B, Q = p.Q, R = p.R, L = Nm, X(n, n);
  Eigen::VectorXd alfar(n2), alfai(n2), beta(n2);
  Eigen::MatrixXd S(nn, nn), T(nn, n2), U(n2, n2);
  const int ldwork = std::max({7 * nn + 16, 16 * n, nn, 3 * m}) * 4;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  std::vector<int> iwork(static_cast<std::size_t>(std::max({1, m, n2})));
  std::vector<int> bwork(static_cast<std::size_t>(n2));
  const char dico = d == RiccatiDomain::Continuous ? 'C' : 'D';
  const char jobl = has_n(p) ? 'N' : 'Z';
  const int lda = n, ldb = n, ldq = n, ldr = m, ldl = n, ldx = n, lds = nn, ldt = nn, ldu = n2;
  double rcond = 0, tol = 0;
  int info = 0;
  sb02od_(&dico, "B", "N", "U", &jobl, "S", &n, &m, &n, A.data(), &lda, B.data(), &ldb, Q.data(), &ldq, R.data(),
          &ldr, L.data(), &ldl, &rcond, X.data(), &ldx, alfar.data(), alfai.data(), beta.data(), S.data(), &lds,
          T.data(), &ldt, U.data(), &ldu, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1,
          1, 1);
  if (info != 0) {
    static const char* why[] = {"",
                                "the extended matrix pencil is singular",
                                "the QZ algorithm failed",
                                "reordering of the generalized eigenvalues failed",
                                "reordering changed the eigenvalues (ill-conditioned problem)",
                                "the stable subspace does not have dimension n (eigenvalues on the stability boundary)",
                                "the solution cannot be formed (U11 singular)"};
    const std::string reason = info > 0 && info <= 6 ? why[info] : "argument " + std::to_string(-info) + " is invalid";
    issues.push_back({"", "the Riccati solver (SLICOT SB02OD) failed: " + reason + " (INFO = " + std::to_string(info) + ")"});
    return false;
  }
  RiccatiSolution sol;
  sol.P = refine(Abar, p.B, 0.5 * (Qbar + Qbar.transpose()), p.R, d, 0.5 * (X + X.transpose()));
  sol.rcond = rcond;
  if (d == RiccatiDomain::Continuous) {
    sol.K = p.R.llt().solve(p.B.transpose() * sol.P + Nm.transpose());
  } else {
    const Eigen::MatrixXd s = p.R + p.B.transpose() * sol.P * p.B;
    sol.K = s.ldlt().solve(p.B.transpose() * sol.P * p.A + Nm.transpose());
  }
  sol.closed_loop = sorted(eigenvalues(p.A - p.B * sol.K));
  sol.residual = riccati_residual(p, d, sol.P);
  for (Eigen::Index i = 0; i < sol.closed_loop.size(); ++i) {
    const auto z = sol.closed_loop(i);
    const bool bad = d == RiccatiDomain::Continuous ? !(z.real() < 0) : !(std::abs(z) < 1);
    if (bad) {
      issues.push_back({"", "the Riccati solution does not stabilize the closed loop (eigenvalue " + cnum(z) +
                                " of A - BK); the problem is too ill-conditioned (rcond " + num(rcond) + ")"});
      return false;
    }
  }
  if (!sol.P.allFinite() || !sol.K.allFinite()) {
    issues.push_back({"", "the Riccati solution is not finite; the problem is too ill-conditioned"});
    return false;
  }
  out = std::move(sol);
  return true;
}

}  // namespace

bool solve_lqr(const LqrProblem& p, RiccatiDomain d, RiccatiSolution& out, std::vector<RiccatiIssue>& issues) {
  // Shape and weight checks on the problem as given (their messages quote its numbers); then the
  // rank tests and the solve in balanced coordinates, transformed back: P = D^-1 P_z D^-1,
  // K = K_z D^-1; the closed-loop eigenvalues are those of a similar matrix.
  issues = check_lqr_shape(p);
  if (!issues.empty()) return false;
  const Eigen::VectorXd D = balancing_scale(p);
  RiccatiSolution s;
  if (!solve_lqr_unbalanced(scaled(p, D), d, s, issues)) return false;
  const Eigen::VectorXd inv = D.cwiseInverse();
  s.P = inv.asDiagonal() * s.P * inv.asDiagonal();
  s.P = 0.5 * (s.P + s.P.transpose());
  s.K = s.K * inv.asDiagonal();
  s.residual = riccati_residual(p, d, s.P);
  out = std::move(s);
  return true;
}

void discretize_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt, Eigen::MatrixXd& Ad,
                    Eigen::MatrixXd& Bd) {
  const auto n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * dt;
  M.topRightCorner(n, m) = B * dt;
  const Eigen::MatrixXd E = M.exp();
  Ad = E.topLeftCorner(n, n);
  Bd = E.topRightCorner(n, m);
}

std::string matrix_text(const Eigen::MatrixXd& m) {
  std::string s = "[";
  char buf[40];
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    s += r ? ", [" : "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", m(r, c));
      s += (c ? ", " : "") + std::string(buf);
    }
    s += "]";
  }
  return s + "]";
}

std::string eigen_text(const Eigen::VectorXcd& v) {
  std::string s = "[";
  char buf[80];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s[%.17g, %.17g]", i ? ", " : "", v(i).real(), v(i).imag());
    s += buf;
  }
  return s + "]";
}

}  // namespace plcrt::math
