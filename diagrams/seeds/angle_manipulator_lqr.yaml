# Seed 002 §2: optimal (LQR) positioning of the angle manipulator, a 180 deg move.
#
# Plant: emulator.angle_manipulator with its default geometry (m = 5 kg, L = 0.5 m, lever l = 30 mm,
# 32 mm bore, 100 mm stroke, dead volume 1e-5 m^3, MPYE valves, 6 bar gauge supply, 20 degC).
# Range: |phi| <= (stroke/2)/l = 0.05/0.03 = 1.667 rad = 95.5 deg, so the 180 deg move is made
# symmetric about mid-stroke, -90 deg -> +90 deg (the linearization point of eq 2.1.2), and uses
# l*pi = 94.2 mm of the 100 mm stroke: 2.9 mm (5.5 deg) are left to each end stop. That fits the
# seed's "180 deg control angle range" (§2.2), so the module's defaults are kept; the margin is
# why the overshoot bound in the tests is small and why the weights below damp the rate.
#
# Model, seed 002 eq (2.1.2): x1 = phi' [rad/s], x2 = phi [rad], x3 = p [bar] (pressure difference
# of one cylinder, both cylinders equal), x1' = a13 x3, x2' = x1, x3' = -a31 x1 + u.
# Numbers from the emulator's parameters (eq 2.1.3; pressures in bar for readable gains):
#   F_n = pi 0.032^2 / 4 = 8.0425e-4 m^2; m L^2 = 5 * 0.5^2 = 1.25 kg m^2 (arm_inertia 0)
#   a13 = 2 F_n l / (m L^2) = 2 * 8.0425e-4 * 0.03 / 1.25 = 3.8604e-5 rad/s^2 per Pa = 3.8604 per bar
#   P = 5.3105e5 Pa abs (4.297 bar gauge): the chambers' pressure with both valves at the 5 V centre,
#       where the supply leak into a chamber equals its exhaust leak (equal ISO 6358 conductances,
#       b = 0.3): ps phi_sub(P/ps) = P (the exhaust is choked, pa/P = 0.19 < b).
#   V = one chamber at mid-stroke = 1e-5 + 8.0425e-4 * 0.05 = 5.0212e-5 m^3 (docs/plants.md: the
#       linearization of the module gives eq 2.1.1 with V = one chamber, not the whole cylinder)
#   a31 = 2 n P F_n l / V with n = 1.2, the Richer-Hurmuzlu exponent of piston motion that the
#       emulator uses by default (eq 2.1.3 is the isothermal n = 1):
#       2 * 1.2 * 5.3105e5 * 8.0425e-4 * 0.03 / 5.0212e-5 = 6.1242e5 Pa/rad = 6.1242 bar/rad
#   u = (R T / V) g (eq 2.1.3) through the valve: spool x = (U - 5 V)/5 V; at the centre each volt
#       adds dm_A/dU = (C/5) ps rho0 phi_sub(P/ps) = (C/5) rho0 P into A (charging, exponent 1.4)
#       and takes dm_B/dU = (C/5) rho0 P out of B (choked, exponent 1.0), so
#       du/dU = (R T / V)(1.4 + 1.0)(C/5) rho0 P
#             = 287 * 293.15 / 5.0212e-5 * 2.4 * 1.24e-9 * 1.185 * 5.3105e5
#             = 3.1380e6 Pa/s per V = 31.380 bar/s per V with the [S6] area fit C = 6.2e-9, and
#       x 2.75e-8 / 6.2e-9 = 4.435 with the emulator's valve, the MPYE-5-1/8-HF's catalogue 700 l/min
#       (docs/devices.md §2a): B = [0, 0, 139.18]', u in V about 5 V. (The model keeps the fixed
#       exponents and the ideal valve's centre; the emulator's energy chambers and the MPYE's 2 %
#       overlap are what the design does not see, with the spool's 100 rad/s and the SDE1's 3 ms
#       lag: after the move the valves limit-cycle at about 20 Hz and the arm creeps past the
#       target, 0.017 rad at 4 s; docs/seeds/angle_manipulator.md.)
#   Neglected as in the seed (§2.1, friction << inertia): f(phi') = 0.5/1.25 = 0.4 1/s and the
#   valve's centre pressure-flow coefficient (leak, about 1.3 1/s on x3); both only add damping.
#   Open loop: eigenvalues 0, +-j sqrt(a13 a31) = +-4.862j rad/s (0.77 Hz).
#
# Cost, eq (2.1.4)/(2.2.2) with Bryson scaling: rho = 1/(5 V)^2 = 0.04 (a half-range valve opening)
# on the fit valve's flow, r2 = 1/(0.1 rad)^2 = 100, r3 = 1/(1 bar)^2 = 1. DECISION: the input is
# weighted by the flow it opens, so with the 4.435 times larger valve rho = 0.04 x 4.435^2 = 0.787;
# then K B, the closed loop of the design, is the same as on the fit valve (the Riccati solution
# scales: B -> a B, rho -> a^2 rho gives K -> K / a). With rho = 0.04 the pressure loop's K3 B
# = 710 rad/s at a 1 ms scan behind the spool and the SDE1's 3 ms lag is unstable: the valves
# chatter 0 / 10 V and the arm ends on its stop (measured). DECISION: eq (2.1.4) has no x1 term (r1 = 0);
# that loop has damping 0.71 (linear overshoot 4.3 % = 7.8 deg on 180 deg, more than the 5.5 deg
# to the end stop); on the ideal fit valve it overshot 2.5 deg at 5 kg and reached the end stop
# with a 7.5 kg gripper. This diagram adds r1 = 8 (s/rad)^2 (same Riccati equation 2.2.1, R1
# diagonal), which kept the move free of overshoot from 2 kg to 10 kg there; on the device valve
# the move ends 1 deg past the target from 2 kg to 10 kg (docs/seeds/angle_manipulator.md).
# The paper's r1 = 0 is a test case. K = R^-1 B' P is solved at compile time (`plcrt inspect`):
#   K = [18.26 V/(rad/s), 50.00 V/rad, 5.431 V/bar] / 4.435 (K2 = sqrt(r2/rho) exactly), closed-loop
#   eigenvalues -156.4, -10.29, -3.77 rad/s (all real; SciPy agrees to 2e-13, see the doc).
#
# Reference, DECISION: a step -90 -> +90 deg at 0.2 s. Seed 002 §2.2 is a regulator
# (u = -K x, eq 2.2.3, Fig. 2: three scaling blocks and one summator) whose deviations "tend to
# zero exponentially"; its "response time inside 2 s for the 180 deg range" is the response to a
# 180 deg setpoint change. So x_ref = [0, target, 0] and u = -K (x - x_ref); the valve limits
# 0..10 V clip the large initial demand.
#
# State estimate, measured channels only (never true_* in the controller): angle from the
# encoder (40000 counts/rev); rate = backward difference of the encoder angle over the 1 ms period,
# through a 2nd-order 15 Hz Butterworth (one count per scan is 0.157 rad/s; 15 Hz = 94 rad/s is
# 9x the -10.3 and 25x the -3.77 rad/s closed-loop poles); p = mean of the two cylinders' pA - pB (pressure
# sensors A1 B1 A2 B2), in bar.
#
# Metrics on ground truth (plant.true_angle), SI units:
#   settle_2pct [s]: from the move's start (0.2 s) until |true_angle - target| stays within 2 % of
#     180 deg = 3.6 deg = 0.06283 rad. final_error [rad]: |true_angle - target| at the end.
#   overshoot [rad]: largest true_angle - target after the start (<= 0: none).
#   valve_min, valve_max [V]: the command the valves get. peak_rate [rad/s]: largest |true rate|.
plcrt: 1
name: angle_manipulator_lqr
doc: Seed 002 §2 LQR (eq 2.1.2, Riccati 2.2.1) on the emulated angle manipulator, 180 deg step -90 -> +90 deg.
period: 1 ms
duration: 4 s

blocks:
  # 180 deg setpoint change at 0.2 s (the arm rests at -90 deg before it).
  ref: {type: signal.step, time: 200 ms, initial: -1.5707963267948966, final: 1.5707963267948966}
  zero: {type: math.constant, value: 0}

  # --- state estimate from the encoder and the pressure sensors ---
  # initial = the plant's initial angle, so the first difference is 0 (no start kick).
  angle_prev: {type: discrete.unit_delay, initial: -1.5707963267948966, in: plant.angle}
  angle_diff: {type: math.sum, signs: +-, in: [plant.angle, angle_prev.y]}
  rate_raw: {type: math.gain, k: 1000, in: angle_diff.y, doc: "1/period (1 ms): backward difference [rad/s]"}
  rate: {type: filter.butterworth, order: 2, fc: 15 Hz, in: rate_raw.y, doc: "x1 estimate [rad/s]"}
  # x3 = ((pA1 - pB1) + (pA2 - pB2)) / 2 in bar (1 bar = 1e5 Pa).
  p_diff: {type: math.gain, k: [[0.5e-5, -0.5e-5, 0.5e-5, -0.5e-5]], in: plant.pressure, doc: "x3 estimate [bar]"}
  x: {type: signal.mux, sizes: [1, 1, 1], in: [rate.y, plant.angle, p_diff.y]}
  x_ref: {type: signal.mux, sizes: [1, 1, 1], in: [zero.y, ref.y, zero.y]}

  # --- optimal control, eqs (2.2.1)-(2.2.3): K from the continuous Riccati equation ---
  lqr:
    type: lqr.gain
    domain: continuous   # eq (2.2.1) is the continuous ARE; fastest pole 156 rad/s = 0.16 rad per 1 ms scan
    a: [[0, 0, 3.8603904], [1, 0, 0], [-6.1242116, 0, 0]]   # eq (2.1.2), a13 [rad/s^2/bar], a31 [bar/rad]
    b: [[0], [0], [139.18]]                                 # [bar/s per V] about the 5 V centre, the HF valve
    q: [[8, 0, 0], [0, 100, 0], [0, 0, 1]]                  # R1 = diag(r1, r2, r3), see above
    r: [[0.787]]                                            # R2 = rho = 0.04 x 4.435^2, see above
    reference: true
    in: {x: x.y, x_ref: x_ref.y}
    doc: "u = -K (x - x_ref) [V about the valve centre]"

  # --- valve commands: both MPYE valves get the same command (the cylinders push together) ---
  centre: {type: math.constant, value: 5}
  u_v: {type: math.sum, signs: ++, in: [lqr.u, centre.y], doc: "unlimited demand [V]"}
  u_sat: {type: math.saturation, lower: 0, upper: 10, in: u_v.y, doc: "MPYE range 0..10 V"}
  cmd: {type: signal.mux, sizes: [1, 1], in: [u_sat.y, u_sat.y]}

  # --- metrics and figure only (read ground truth, feed nothing back) ---
  err_true: {type: math.sum, signs: +-, in: [plant.true_angle, ref.y]}
  err_abs: {type: math.abs, in: err_true.y}
  angle_view: {type: signal.mux, sizes: [1, 1], in: [ref.y, plant.true_angle], doc: "figure: [reference, true angle]"}

io:
  plant:
    type: emulator.angle_manipulator
    initial_angle: -90 deg     # the move is symmetric about mid-stroke (see the range above)
    in: {valve_cmd: cmd.y}

metrics:
  settle_2pct: {settling_time: plant.true_angle, target: 1.5707963267948966, band: 0.06283185307179587, from: 200 ms,
                doc: "s from the move's start until |true_angle - target| <= 2 % of 180 deg"}
  final_error: {final: err_abs.y, doc: "rad, |true_angle - target| at the end"}
  overshoot: {max: err_true.y, from: 200 ms, doc: "rad, largest true_angle - target (<= 0: none)"}
  valve_min: {min: u_sat.y, doc: "V, lowest valve command"}
  valve_max: {max: u_sat.y, doc: "V, highest valve command"}
  peak_rate: {max_abs: plant.true_rate, doc: "rad/s"}
