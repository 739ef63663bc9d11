#include "basic_math.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

namespace plcrt::basic::math {

std::uint64_t splitmix64_next(std::uint64_t& x) {
  // Reference: prng.di.unimi.it/splitmix64.c
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void Xoshiro256ss::seed(std::uint64_t seed_value) {
  std::uint64_t x = seed_value;
  for (auto& w : s) w = splitmix64_next(x);
}

static inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

std::uint64_t Xoshiro256ss::next() {
  // Reference: prng.di.unimi.it/xoshiro256starstar.c
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

double Xoshiro256ss::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Xoshiro256ss::uniform_pm1() { return 2.0 * uniform() - 1.0; }

double det_log(double x) {
  // frexp and ldexp are exact; the rest is +, -, *, / in a fixed order.
  int e = 0;
  double m = std::frexp(x, &e);  // x = m 2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  // 2 atanh(s) = 2 (s + s^3/3 + s^5/5 + ...), Horner from the highest term kept (s^27).
  double p = 1.0 / 27.0;
  for (int k = 25; k >= 1; k -= 2) p = p * s2 + 1.0 / static_cast<double>(k);
  const double ln_m = 2.0 * s * p;
  // ln 2 split into a high part with trailing zero bits (e * hi exact for |e| < 2^11) and a low part.
  constexpr double ln2_hi = 6.93147180369123816490e-01;
  constexpr double ln2_lo = 1.90821492927058770002e-10;
  const double de = static_cast<double>(e);
  return de * ln2_hi + (ln_m + de * ln2_lo);
}

double normal_polar(Xoshiro256ss& g, double& spare, bool& has_spare) {
  if (has_spare) {
    has_spare = false;
    return spare;
  }
  double u = 0, v = 0, s = 0;
  do {  // accepted with probability pi/4; the expected number of rounds is 1.27
    u = g.uniform_pm1();
    v = g.uniform_pm1();
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * det_log(s) / s);
  spare = v * f;
  has_spare = true;
  return u * f;
}

std::size_t find_interval(std::span<const double> bp, double u) {
  const std::size_t n = bp.size();
  if (u <= bp[0]) return 0;
  if (u >= bp[n - 1]) return n - 2;
  // upper_bound: first breakpoint > u; u lies in [bp[i-1], bp[i]).
  auto it = std::upper_bound(bp.begin(), bp.end(), u);
  return static_cast<std::size_t>(it - bp.begin()) - 1;
}

double interp1(std::span<const double> bp, std::span<const double> v, double u, Interp in, Extrap ex) {
  const std::size_t n = bp.size();
  if (ex == Extrap::Clamp || in != Interp::Linear) {
    if (u <= bp[0]) return v[0];
    if (u >= bp[n - 1]) return v[n - 1];
  }
  const std::size_t i = find_interval(bp, u);
  switch (in) {
    case Interp::Previous:
      return v[i];
    case Interp::Nearest:
      // A tie (u exactly half-way) goes to the upper breakpoint.
      return (u - bp[i]) < (bp[i + 1] - u) ? v[i] : v[i + 1];
    case Interp::Linear:
      break;
  }
  const double f = (u - bp[i]) / (bp[i + 1] - bp[i]);
  return v[i] + f * (v[i + 1] - v[i]);
}

double interp2(std::span<const double> rb, std::span<const double> cb, std::span<const double> table, double ur,
               double uc, Extrap ex) {
  const std::size_t nc = cb.size();
  if (ex == Extrap::Clamp) {
    ur = std::clamp(ur, rb.front(), rb.back());
    uc = std::clamp(uc, cb.front(), cb.back());
  }
  const std::size_t i = find_interval(rb, ur), j = find_interval(cb, uc);
  const double fr = (ur - rb[i]) / (rb[i + 1] - rb[i]);
  const double fc = (uc - cb[j]) / (cb[j + 1] - cb[j]);
  const double t00 = table[i * nc + j], t01 = table[i * nc + j + 1];
  const double t10 = table[(i + 1) * nc + j], t11 = table[(i + 1) * nc + j + 1];
  const double top = t00 + fc * (t01 - t00);
  const double bot = t10 + fc * (t11 - t10);
  return top + fr * (bot - top);
}

Zoh2 zoh_second_order(double wn, double zeta, double dt) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 1) = 1.0;
  m(1, 0) = -wn * wn;
  m(1, 1) = -2.0 * zeta * wn;
  m(1, 2) = wn * wn;
  const Eigen::Matrix3d e = (m * dt).exp();
  Zoh2 z;
  z.phi = {e(0, 0), e(0, 1), e(1, 0), e(1, 1)};
  z.gamma = {e(0, 2), e(1, 2)};
  return z;
}

}  // namespace plcrt::basic::math
