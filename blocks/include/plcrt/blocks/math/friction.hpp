#pragma once
// Stribeck friction (seed 003 eq (5), lost in extraction; the standard static form, e.g.
// B. Armstrong-Helouvry, P. Dupont, C. Canudas de Wit, "A survey of models, analysis tools and
// compensation methods for the control of machines with friction", Automatica 30(7) 1994, eq (4)):
//   F(v) = (Fc + (Fs - Fc) exp(-|v/vs|^delta)) sgn(v) + b v
// with Fs the breakaway (maximum static) force, Fc the Coulomb force, vs the Stribeck velocity,
// delta the Stribeck exponent (seed 003: "arbitrary exponent", 2 = Gaussian) and b the viscous
// coefficient. sgn is discontinuous at v = 0, which makes a compensator chatter on sensor noise;
// it is replaced by a smooth sign of width v_eps:
//   tanh:   sgn_s(v) = tanh(v / v_eps)
//   linear: sgn_s(v) = clamp(v / v_eps, -1, 1)
// (v_eps = 0 gives the exact sgn with sgn(0) = 0). F is odd in v in every variant.
#include <cstdint>

namespace plcrt::friction {

enum class Smoothing : std::uint8_t { Tanh, Linear };

struct Stribeck {
  double fs = 0.0, fc = 0.0, vs = 1e-2, delta = 2.0, b = 0.0;
  double v_eps = 0.0;
  Smoothing smoothing = Smoothing::Tanh;
};

double smooth_sign(double v, double v_eps, Smoothing s);
double stribeck_force(const Stribeck& m, double v);

}  // namespace plcrt::friction
