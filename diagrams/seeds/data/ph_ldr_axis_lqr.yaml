# One axis of a PH-LDR position controller for the corrected emulator (energy chambers, the
# MPYE-5-1/8-HF device valve at 700 l/min, SDE1 pressure sensors, the module's friction 50 / 35 N
# with a 0.01 m/s Stribeck speed), where the paper's fuzzy-PID + NNPC goes unstable (the HF valve
# is 4.4 times the flow it was tuned on): a force-state LQR with a low-frequency dither on the
# valve command, its weights tuned for the dithered axis (beyond seed 000).
#
# State feedback (LQR) on x = (integral of the error, position, speed, cylinder force), the force
# A (p_A - p_B) from the two pressure sensors, plus feedforward of the reference speed (the valve
# opening that carries it), the reference acceleration and the Coulomb friction.
#   Model (linearised at mid-stroke, both chambers at the device valve's centre pressure
#   p0 = 6.41 bar abs, V0 = 1.477e-4 m^3, 24 degC):
#     speed:  m v' = F - b v,                 m = 1.2 kg (carriage + arm and platform shares, assumed), b = 11.6 N s/m
#     force:  F' = K_u (u - 5 V) - K_v v,     K_v = 2 k p0 A^2 / V0 = 2927 N/m (the air spring),
#             K_u = A (k R T / V0) (G_A + G_B) / 5 V = 2512 N/(s V), G the ISO 6358 flow gains of
#             the supply -> A path (subsonic at p0/ps) and the B -> exhaust path (choked)
#
# Why the dither. Without it the axis stick-slips at every speed of the star (0.05-0.3 m/s): the
# carriage sticks, the chambers wind up to the 50 N breakaway, it jumps at ~0.3 m/s, the 15 N drop
# to the 35 N Coulomb level over 0.01 m/s (a negative damping of ~1500 N s/m) is more than the
# force loop can take back (the spool's 100 rad/s bounds it), and it sticks again; the errors
# reach 12-15 mm. A periodic pressure difference of a few tens of newtons, well above the position
# loop's bandwidth and below the spool's roll-off, drives the carriage's velocity through the
# Stribeck band 50 times a second with an amplitude (~0.12 m/s) far above the Stribeck speed, so
# the slow motion sees the friction averaged over the dither cycle: a smooth, nearly Coulomb
# level without the breakaway peak, and the stick-slip limit cycle is gone. For a flow valve on an
# air spring the dither has to be low in frequency: the force per volt is K_u / w times the
# spool's second-order roll-off, about 6 N/V at 25 Hz but under 1 N/V at 50 Hz (the 50-200 Hz of
# proportional-solenoid practice does nothing here). Measured at 5 V, 25 Hz: a +-40 N
# pressure-difference ripple, +-0.9 mm of carriage ripple (F / (m w^2)), ~1 mm of platform ripple
# in x and y and 0.15 mm in z; the command sits on its 0 / 10 V limits about 30 % of the time
# (the dither is clipped, which the loop tolerates). Star, median e_3D over noise seeds 1-6:
# 25 Hz needs >= 4.5 V (plateau 4.5-6 V, 3.0-3.1 mm; 4 V 3.5 mm, 3.5 V 4.7 mm, 2 V 8.2 mm, none
# 14.1 mm); 22 Hz and 28 Hz at 5 V give 5.1 and 5.6 mm; 50-200 Hz at 0.1-0.4 V (with the
# undithered weights) 12.6-14.2 mm. The three axes' dithers are 120 degrees
# apart (dith_ph per axis instance): 3.1 mm against 3.6 mm with all three in phase.
#
# Weights Q = diag(qz, qe, qv, qf), R = r and the feedforward gains: the weights of the same LQR
# without dither (qz 2.56e8, r 900, kv 5.6, f_ff 21, from a random search on the star), then a
# coordinate search with the dither on, scored by the worst
# e_3D over noise seeds 1-6 of the star and the helix against the paper's 6.5 / 6.1 mm. With the
# friction averaged by the dither the loop can be stiffer: a larger integral weight, a cheaper
# control (r 900 -> 320), and less speed and Coulomb feedforward (kv 5.6 -> 4.5 V s/m, f_ff
# 21 -> 19.5 N); qe, qv, qf barely matter here. The re-tuning takes the star from 4.3 to 3.1 mm
# and the helix from 5.8 to 4.2 mm (median e_3D over seeds 1-6, dither on); without the dither
# the re-tuned weights are no better than the old ones (14.1 mm).
# Limits: the dither amplitude needed grows with the breakaway friction. One factor at a time
# (star, median / worst e_3D over seeds 1-6): friction x 1.3 6.3 / 7.4 mm, x 0.7 4.5 / 4.5 mm
# (the fixed Coulomb feedforward is then too large), 5 bar supply 5.4 / 5.4 mm, 7 bar 3.6 / 3.7,
# 35 degC 3.5 / 3.5, valve flow x 0.85 5.0 / 5.1, x 1.15 3.5 / 3.6, payload 0.5 kg 3.2 / 3.4.
# Breakaway force at rest. Where the envelope fails without it (5 bar,
# friction x 1.3, valve flow x 0.85) the carriage does not slide through a reversal of the
# reference: the dither's force swing is smaller (less supply, less flow) and the breakaway higher
# (65 N), the carriage rests for ~0.4 s while the force loop winds the chambers from about -35 N
# to +65 N, the error grows to ~10 mm and the release overshoots. The fixed Coulomb feedforward
# cannot be raised to cover it: it then over-compensates the dither-averaged sliding friction at
# every other point (f_ff 25 / 30 N: worse nominally and at that corner). The force reference
# therefore gets a term only while the reference moves and the carriage rests:
#   f_stk = k_stk * sat(1 - |v_lp| k_rest, 0, 1) * fsat,   k_stk = 10 N, k_rest = 200 s/m (5 mm/s),
# v_lp the encoder speed through a 2nd-order 8 Hz Butterworth (the 25 Hz dither ripple of
# +-0.12 m/s reduced to a few mm/s, so the indicator reads the mean motion, not the ripple), fsat
# the smoothed direction of the reference motion. It adds breakaway force exactly while the
# carriage is stuck and vanishes once it slides, so the sliding feedforward stays at f_ff.
# Envelope (tools/sweep_envelope.sh, 729 corners), star within 6.5 mm: 597 -> 652 (friction x 1.3:
# 121 -> 172 of 243; 5 bar: 166 -> 187), worst 14.2 -> 10.8 mm (5 bar, friction x 1.3, valve x
# 0.85, still failing); helix within 6.1 mm: 554 -> 616 (friction x 1.3: 93 -> 146), worst 19.1 ->
# 18.3 mm. Nominal (seeds 1-6, median / worst): star 3.05 / 3.21 mm (without the term 3.08 /
# 3.11), helix 4.26 / 4.31 mm (4.16 / 4.18). Sensitivity: k_stk 15 N gives 669 star corners but
# 542 helix corners (the helix at friction x 1.0 suffers) and a worst star corner of 14.7 mm;
# 20 N 625 star corners; at 15 N, rest speed 3 mm/s (5 Hz filter) 655, 10 mm/s (8 Hz) 654, filter
# 5 / 12 Hz (5 mm/s) 660 / 671 star corners, the 5 and 12 Hz filters at 3.4-3.5 mm nominally.
# Not kept: a dither amplitude raised with |error| or with the rest indicator (worse at every
# gain: the larger ripple and the longer clipping on the 0 / 10 V limits cost more than the
# smaller breakaway gains), a larger constant dither (6-8 V, on 8 corners of the envelope: fewer
# within 6.5 mm), an online Coulomb level (integrator of error x direction, bounded 15-40 N: no
# gain on those 8 corners), a larger LQR force weight (qf x 10: 595 corners) or integral weight
# (no gain on the 8 corners).
doc: LQR on (integral of the error, position, speed, cylinder force) of one PH-LDR axis, with a 25 Hz valve dither against stick-slip and a breakaway force while the carriage rests (beyond seed 000)
inputs: [rho, q, pa, pb]
outputs: {v: sat.y, e: err.y, f: force.y, u_lqr: lqr.u}
params:
  qz: 7.2e8
  qe: 3e4
  qv: 18
  qf: 0.003
  r: 320
  kv: 4.5
  m_ff: 2.4
  f_ff: 19.5
  f_band: 100
  vtau: 5 ms
  atau: 20 ms
  dith_a: 5
  dith_f: 25 Hz
  dith_ph: 0
  k_stk: 10
  k_rest: 200
  stk_fc: 8 Hz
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
  qlp: {type: filter.butterworth, order: 2, fc: $stk_fc, in: qdot.y, doc: "carriage speed without most of the 25 Hz dither ripple"}
  qlpa: {type: math.abs, in: qlp.y}
  one: {type: math.constant, value: [1]}
  stk_q: {type: math.gain, k: $k_rest, in: qlpa.y, doc: "speed / v_stk, v_stk = 1 / k_rest = 5 mm/s"}
  stk_d: {type: math.sum, signs: "+-", in: [one.y, stk_q.y]}
  stk: {type: math.saturation, lower: 0, upper: 1, in: stk_d.y, doc: "rest indicator: 1 at rest, 0 at or above v_stk = 1 / k_rest"}
  fstk0: {type: math.product, ops: "**", in: [stk.y, fsat.y]}
  fstk: {type: math.gain, k: $k_stk, in: fstk0.y, doc: "breakaway force asked for while the reference moves and the carriage rests [N]"}
  fref: {type: math.sum, signs: "+++", in: [ffr.y, fma.y, fstk.y], doc: "reference force [N]: Coulomb + breakaway + acceleration"}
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
  dith: {type: valve.dither, amplitude: $dith_a, frequency: $dith_f, phase: $dith_ph, in: sum.y, doc: "25 Hz dither against stick-slip (averages the Stribeck friction)"}
  sat: {type: math.saturation, lower: 0, upper: 10, in: dith.y, doc: "MPYE command range 0..10 V"}
