#pragma once
// Pure math behind the basic blocks, apart from the block adapters so it can be tested alone:
// a platform-independent Gaussian noise generator, table interpolation, and the exact
// zero-order-hold discretisation of the second-order low-pass.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace plcrt::basic::math {

// ---- Random numbers (signal.noise) ----------------------------------------------------------
// std::normal_distribution is implementation-defined, so the generator is written here:
// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014)
// expands the seed into the 256-bit state of xoshiro256** (Blackman & Vigna, "Scrambled linear
// pseudorandom number generators", ACM TOMS 47(4), 2021; reference code prng.di.unimi.it).
// Uniform doubles take the top 53 bits (exact, no rounding). Gaussian values come from the
// Marsaglia polar method (Marsaglia & Bray, SIAM Review 6(3), 1964), which needs only +, *, /,
// sqrt (all correctly rounded by IEEE 754) and a logarithm; the logarithm is det_log below, built
// from the same exact operations in a fixed order, so the sequence is bitwise identical on every
// IEEE 754 platform (provided the compiler does not contract a*b+c into an FMA; GCC and Clang do
// not in ISO C++ mode on x86-64).
std::uint64_t splitmix64_next(std::uint64_t& x);

struct Xoshiro256ss {
  std::array<std::uint64_t, 4> s{};
  void seed(std::uint64_t seed);     // s = four SplitMix64 outputs from `seed`
  std::uint64_t next();
  double uniform();                  // [0, 1), 53-bit resolution
  double uniform_pm1();              // (-1, 1) ... [-1, 1): 2 u - 1
};

// Natural logarithm for x > 0 from exact operations only: x = m 2^e with m in [sqrt(1/2),
// sqrt(2)), ln x = e ln 2 + 2 atanh(s), s = (m-1)/(m+1), |s| < 0.172, atanh by its odd series to
// s^27 (truncation < 1e-21 relative). Accuracy: a few ulp of std::log (tested: < 1e-15 relative).
double det_log(double x);

// One standard-normal value by the polar method; `spare` / `has_spare` keep the second value of
// each accepted pair (the caller stores them in the block state).
double normal_polar(Xoshiro256ss& g, double& spare, bool& has_spare);

// ---- Table lookup (lookup.table1d / table2d) -----------------------------------------------
// Index i of the interval [bp[i], bp[i+1]] holding u, clamped to [0, n-2]; bp strictly increasing,
// n >= 2. Binary search, no allocation.
std::size_t find_interval(std::span<const double> bp, double u);

enum class Interp { Linear, Nearest, Previous };
enum class Extrap { Clamp, Linear };
double interp1(std::span<const double> bp, std::span<const double> v, double u, Interp in, Extrap ex);
// Bilinear interpolation on a grid: table is row-major, rows = rb.size(), cols = cb.size(); both
// breakpoint lists strictly increasing with >= 2 entries. Extrap::Clamp clamps each coordinate
// to its range; Extrap::Linear continues the edge cells' bilinear surface.
double interp2(std::span<const double> rb, std::span<const double> cb, std::span<const double> table, double ur,
               double uc, Extrap ex);

// ---- Second-order low-pass (discrete.filter2) -----------------------------------------------
// H(s) = wn^2 / (s^2 + 2 zeta wn s + wn^2) in the state space x = [y, dy/dt]:
//   A = [[0, 1], [-wn^2, -2 zeta wn]], B = [0, wn^2]^T, y = x_1.
// Exact zero-order-hold discretisation: x_{k+1} = Phi x_k + Gamma u_k with Phi = e^{A dt},
// Gamma = int_0^dt e^{A s} ds B, both read off the exponential of the augmented matrix
// [[A, B], [0, 0]] dt (Van Loan, IEEE TAC 23(3), 1978), computed with Eigen's MatrixFunctions.
struct Zoh2 {
  std::array<double, 4> phi{};   // row-major 2x2
  std::array<double, 2> gamma{};
};
Zoh2 zoh_second_order(double wn, double zeta, double dt);

}  // namespace plcrt::basic::math
