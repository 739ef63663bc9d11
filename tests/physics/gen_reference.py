#!/usr/bin/python3
"""Reference trajectories for tests/physics/cylinder_test.cpp (ScipyReference), integrated with
scipy's solve_ivp (Radau, rtol 1e-11) from an independent Python transcription of the model:

  ISO 6358 flow (MathWorks/MapleSim docs [S8], [S9]) with the laminar region above beta_lam,
  Richer & Hurmuzlu 2000 chamber equation (alpha_in 1.4, alpha_out 1.0, alpha 1.2),
  rod-less slider  m dv/dt = A (pa - pb) - b v,
  valve fully open towards +x: P->A and B->R at C_max; covered lands sealed (|s| = 1).

Run: /usr/bin/python3 tests/physics/gen_reference.py  -> prints the C++ table pasted in the test.
"""
import math
from scipy.integrate import solve_ivp

R, T, T0, RHO0 = 287.0, 293.15, 293.15, 1.185
PS, PE = 701325.0, 101325.0
C, B, BL = 6.2e-9, 0.21, 0.999
A, L, V0, M, BV = 4.909e-4, 0.5, 1e-5, 1.1, 40.0


def mdot(pu, pd):
    if pu <= pd:
        return -mdot(pd, pu)
    ch = C * pu * RHO0 * math.sqrt(T0 / T)
    r = pd / pu
    ell = lambda x: math.sqrt(max(0.0, 1.0 - ((x - B) / (1.0 - B)) ** 2))
    if r <= B:
        return ch
    if r <= BL:
        return ch * ell(r)
    return ch * ell(BL) * (1.0 - r) / (1.0 - BL)


def rhs(t, y):
    x, v, pa, pb = y
    va, vb = V0 + A * x, V0 + A * (L - x)
    ma = mdot(PS, pa)          # into A from supply
    mb = -mdot(pb, PE)         # into B (negative: out to exhaust)
    def rate(p, V, dV, m):
        n = 1.4 if m >= 0 else 1.0
        return R * T / V * n * m - 1.2 * p / V * dV
    return [v, (A * (pa - pb) - BV * v) / M, rate(pa, va, A * v, ma), rate(pb, vb, -A * v, mb)]


times = [0.01, 0.02, 0.05, 0.1, 0.15]
sol = solve_ivp(rhs, (0.0, times[-1]), [0.05, 0.0, 3.0e5, 3.0e5], method="Radau", rtol=1e-11, atol=[1e-12, 1e-10, 1e-4, 1e-4],
                t_eval=times)
print("// t, x, v, pa, pb  (gen_reference.py, scipy solve_ivp Radau rtol 1e-11)")
for i, t in enumerate(sol.t):
    print("    {%.3f, %.12e, %.12e, %.12e, %.12e}," % (t, sol.y[0][i], sol.y[1][i], sol.y[2][i], sol.y[3][i]))
