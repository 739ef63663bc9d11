#pragma once
// Random variables of the piecewise-quadratic kinds, for the tests of the spline closed form:
// zmf at the left end, smf at the right, and between them triangles and trapezoids, with pimf
// too when `with_pimf` (fuzzylite has no twin of pimf, so its comparison leaves it out).
#include <random>
#include <string>

#include "plcrt/blocks/fuzzy/fis.hpp"

namespace spline_terms {
using namespace plcrt::fuzzy;

inline Variable spline_variable(std::mt19937& rng, const std::string& name, double lo, double hi, bool with_pimf) {
  Variable v{name, lo, hi, {}, {}};
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 4 + static_cast<int>(rng() % 3);
  const double step = (hi - lo) / (n - 1);
  for (int k = 0; k < n; ++k) {
    const double c = lo + k * step + 0.2 * step * (u(rng) - 0.5);
    const double wl = step * (0.5 + u(rng)), wr = step * (0.5 + u(rng));
    Term t{"T" + std::to_string(k), MfType::Trimf, {c - wl, c, c + wr}, {}};
    const std::vector<double> plateau = {c - wl, c - 0.1 * step, c + 0.1 * step, c + wr};
    if (k == 0) t.type = MfType::Zmf, t.params = {c, c + wr};
    else if (k == n - 1) t.type = MfType::Smf, t.params = {c - wl, c};
    else if (with_pimf) {
      switch (rng() % 3) {
        case 0: break;  // the triangle
        case 1: t.type = MfType::Pimf, t.params = plateau; break;
        default: t.type = MfType::Trapmf, t.params = plateau; break;
      }
    } else if (rng() % 2) {
      t.type = MfType::Trapmf, t.params = plateau;
    }
    v.terms.push_back(std::move(t));
  }
  return v;
}
}  // namespace spline_terms
