#pragma once
// Algebraic Riccati equations and LQR gains (seed 002 §2.2, eqs (2.2.1)-(2.2.3)), as free
// functions apart from any block (DESIGN.md: math in a math layer, the block a thin wrapper).
//
// Continuous (CARE), cost J = int x'Qx + u'Ru + 2x'Nu dt:
//   A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0,   K = R^-1 (B'P + N'),   u = -Kx.
// Seed 002 eq (2.2.1) prints "AP + PA"; the transpose on the first A is lost in extraction (the
// equation is only symmetric with A'P), so the textbook form above is what is solved.
// Discrete (DARE), cost J = sum x'Qx + u'Ru + 2x'Nu:
//   A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0,   K = (R + B'PB)^-1 (B'PA + N').
//
// The solver is SLICOT SB02OD (generalized Schur method on the extended pencil, which handles
// the cross term without forming R^-1 explicitly), followed by Newton refinement (Kleinman's
// iteration for the CARE, Hewer's for the DARE; Lyapunov solves by SLICOT SB03MD) while the
// residual falls: the Schur solution loses digits when R is tiny beside B'PB. Before solving, the inputs are checked and a
// problem that has no stabilizing solution is refused with the reason: (A, B) not stabilizable
// or (Q - N R^-1 N', A - B R^-1 N') not detectable, both by the PBH rank test.
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace plcrt::math {

enum class RiccatiDomain { Continuous, Discrete };

struct LqrProblem {
  Eigen::MatrixXd A, B, Q, R;
  Eigen::MatrixXd N;  // n x m cross weight; empty (0x0) = none
};

// One problem found in a problem statement: which matrix ("A", "B", "Q", "R", "N", or "" for
// the pair as a whole) and a message that says what was found and what was expected.
struct RiccatiIssue {
  std::string matrix;
  std::string message;
};

struct RiccatiSolution {
  Eigen::MatrixXd P;                    // stabilizing solution, symmetric
  Eigen::MatrixXd K;                    // m x n gain, u = -K x
  Eigen::VectorXcd closed_loop;         // eigenvalues of A - B K, sorted by real part then imag
  double residual = 0;                  // ||Riccati(P)||_F / (sum of the norms of its terms)
  double rcond = 0;                     // SLICOT's reciprocal condition estimate of the solve
};

// Sizes, symmetry of Q and R, Q - N R^-1 N' positive semidefinite, R positive definite.
std::vector<RiccatiIssue> check_lqr_shape(const LqrProblem& p);

// PBH test: every eigenvalue lambda of A outside the stable region (Re >= 0 continuous,
// |lambda| >= 1 discrete) must have rank [A - lambda I, B] = n. Returns "" or the reason.
std::string check_stabilizable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, RiccatiDomain d);
// PBH dual: rank [A - lambda I; C] = n for those eigenvalues, with C'C = Qbar (Qbar PSD, so the
// null space of Qbar is that of C and Qbar itself can stand in for C). Returns "" or the reason.
std::string check_detectable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Qbar, RiccatiDomain d);

// Solves the Riccati equation of the domain. On failure returns false with the issues (shape
// problems, not stabilizable, not detectable, solver failure); `out` is then untouched. The
// states are balanced first by a diagonal power-of-2 scaling (as SciPy's solve_*_are with
// balanced=True), so a model in mixed SI units (a pressure in Pa next to an angle in rad) gets
// the same K as the same model in well-scaled units.
bool solve_lqr(const LqrProblem& p, RiccatiDomain d, RiccatiSolution& out, std::vector<RiccatiIssue>& issues);

// Relative residual of P in the Riccati equation of the domain (the definition in
// RiccatiSolution::residual), for tests and for the solver's own check.
double riccati_residual(const LqrProblem& p, RiccatiDomain d, const Eigen::MatrixXd& P);

// Zero-order-hold discretisation over dt: exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]
// (Van Loan), with Eigen's matrix exponential (unsupported/MatrixFunctions, scaling and squaring
// with a Pade approximant).
void discretize_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt, Eigen::MatrixXd& Ad,
                    Eigen::MatrixXd& Bd);

// Eigen's eigenvalue solvers behind plain functions: only riccati.cpp instantiates them, since
// each instantiation of EigenSolver or SelfAdjointEigenSolver costs tens of seconds of compile
// time at -O3 in every file that uses it (the CLI and the tests call these).
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A);            // Eigen::EigenSolver, unsorted
Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& A);  // SelfAdjointEigenSolver, ascending

// "[[1, 2], [3, 4]]" with 17 significant digits (diagram syntax, for derived()).
std::string matrix_text(const Eigen::MatrixXd& m);
// "[[re, im], ...]"
std::string eigen_text(const Eigen::VectorXcd& v);

}  // namespace plcrt::math
