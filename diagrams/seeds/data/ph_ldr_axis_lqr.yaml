# One axis of a PH-LDR position controller that goes beyond seed 000, for the corrected
# emulator (energy chambers, the MPYE-5-1/8-HF device valve at 700 l/min, SDE1 pressure
# sensors, the module's friction; docs/seeds/ph_ldr.md, "On the corrected emulator"), where the
# paper's fuzzy-PID + NNPC goes unstable: the HF valve is 4.4 times the flow it was tuned on.
# State feedback (LQR) on x = (integral of the error, position, speed, cylinder force), the force
# A (p_A - p_B) from the two pressure sensors: the force state is what the paper's loop lacks,
# and what damps the chambers' air spring against the larger valve.
#   Model (linearised at mid-stroke, both chambers at the device valve's centre pressure
#   p0 = 6.41 bar abs, V0 = 1.477e-4 m^3, 24 degC, derived here, not fitted):
#     speed:  m v' = F - b v,                 m = 1.2 kg (carriage + arm and platform shares, assumed), b = 11.6 N s/m
#     force:  F' = K_u (u - 5 V) - K_v v,     K_v = 2 k p0 A^2 / V0 = 2927 N/m (the air spring),
#             K_u = A (k R T / V0) (G_A + G_B) / 5 V = 2512 N/(s V), G the ISO 6358 flow gains of
#             the supply -> A path (subsonic at p0/ps) and the B -> exhaust path (choked)
#   Weights Q = diag(qz, qe, qv, qf), R = r: a random search on the star at the nominal corrected
#   plant (as the paper's diagram's base gains were found), from Bryson-like starting values.
# Feedforward: the valve opening that carries the reference speed (kv [V s/m], K_v / K_u = 1.17
# in the model; the search took more), and the force m_ff rho'' + F_f sat(rho' / 0.01 m/s) for
# the reference's acceleration and the Coulomb friction.
doc: LQR on (integral of the error, position, speed, cylinder force) of one PH-LDR axis (beyond seed 000)
inputs: [rho, q, pa, pb]
outputs: {v: sat.y, e: err.y, f: force.y, u_lqr: lqr.u}
params:
  qz: 2.56e8
  qe: 3e4
  qv: 18
  qf: 0.003
  r: 900
  kv: 5.6
  m_ff: 2.4
  f_ff: 21
  f_band: 100
  vtau: 5 ms
  atau: 20 ms
blocks:
  err: {type: math.sum, signs: "+-", in: [$q, $rho], doc: "q - rho [m]"}
  z: {type: discrete.integrator, in: err.y, limited: true, lower: -0.05, upper: 0.05, doc: "integral of the error [m s], bounded"}
  rdot: {type: discrete.derivative, tau: $vtau, in: $rho, doc: "reference speed"}
  rddot: {type: discrete.derivative, tau: $atau, in: rdot.y, doc: "reference acceleration"}
  qdot: {type: discrete.derivative, tau: $vtau, in: $q, doc: "speed from the 1 um encoder"}
  dp: {type: math.sum, signs: "+-", in: [$pa, $pb]}
  force: {type: math.gain, k: 4.909e-4, in: dp.y, doc: "cylinder force A (p_A - p_B) [N], 25 mm bore"}
  fdir: {type: math.gain, k: $f_band, in: rdot.y}
  fsat: {type: math.saturation, lower: -1, upper: 1, in: fdir.y, doc: "direction of the reference motion, smoothed"}
  ffr: {type: math.gain, k: $f_ff, in: fsat.y}
  fma: {type: math.gain, k: $m_ff, in: rddot.y}
  fref: {type: math.sum, signs: "++", in: [ffr.y, fma.y], doc: "reference force [N]"}
  zero: {type: math.constant, value: [0]}
  x: {type: signal.mux, sizes: [1, 1, 1, 1], in: [z.y, $q, qdot.y, force.y]}
  xr: {type: signal.mux, sizes: [1, 1, 1, 1], in: [zero.y, $rho, rdot.y, fref.y]}
  lqr:
    type: lqr.gain
    a: [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, -9.667, 0.8333], [0, 0, -2927, 0]]
    b: [[0], [0], [0], [2512]]
    q: [[$qz, 0, 0, 0], [0, $qe, 0, 0], [0, 0, $qv, 0], [0, 0, 0, $qf]]
    r: [[$r]]
    reference: true
    in: {x: x.y, x_ref: xr.y}
    doc: "u = -K (x - x_ref) [V about the valve centre]"
  kvr: {type: math.gain, k: $kv, in: rdot.y}
  mid: {type: math.constant, value: [5]}
  sum: {type: math.sum, signs: "+++", in: [mid.y, lqr.u, kvr.y]}
  sat: {type: math.saturation, lower: 0, upper: 10, in: sum.y, doc: "MPYE command range 0..10 V"}
