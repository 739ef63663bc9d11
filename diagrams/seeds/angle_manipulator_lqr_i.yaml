# The angle manipulator of seed 002 §2 (the move of angle_manipulator_lqr.yaml, 180 deg) on the
# corrected emulator: energy chambers, the MPYE-5-1/8-HF device valves (700 l/min, spool,
# overlap, NI 9263), SDE1 pressure sensors and seal friction on both cylinders (50 N breakaway,
# 40 N Coulomb each: assumed, a 32 mm cylinder's order of magnitude; docs/seeds/angle_manipulator.md).
# There the paper's LQR (angle_manipulator_lqr.yaml) settles within 2 % in 1.75 s but not to rest:
# its valves limit-cycle at 20 Hz and the arm creeps past the target (0.017 rad at 4 s); with a
# larger input weight the seal friction holds it 0.07 rad short. Beyond the paper: the same LQR structure with the integral of the
# angle error as a fourth state, and eq (2.1.2)'s input gain scaled to the HF valve's flow.
#   x = (rate, angle, pressure difference [bar], integral of the angle error [rad s]),
#   A and B of eq (2.1.2) (B x 4.44 = 2.75e-8 / 6.2e-9, the HF valve against the fit the
#   paper's numbers were derived on; angle_manipulator_lqr.yaml rounds it to x 4.435), the
#   integral row d/dt z = angle - target.
#   Weights: r3 and rho as the paper's, r1, r2, q_z and the integral's bound +-0.02 rad s from a
#   grid over the settling time and the overshoot (docs/seeds/angle_manipulator.md).
plcrt: 1
name: angle_manipulator_lqr_i
doc: Seed 002 §2 LQR with integral action on the corrected angle manipulator emulator, 180 deg step -90 -> +90 deg.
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
  # z = integral of (angle - target), bounded so that the 180 deg move does not wind it up.
  err_meas: {type: math.sum, signs: +-, in: [plant.angle, ref.y]}
  z: {type: discrete.integrator, in: err_meas.y, limited: true, lower: -0.02, upper: 0.02, doc: "x4 [rad s]"}
  x: {type: signal.mux, sizes: [1, 1, 1, 1], in: [rate.y, plant.angle, p_diff.y, z.y]}
  x_ref: {type: signal.mux, sizes: [1, 1, 1, 1], in: [zero.y, ref.y, zero.y, zero.y]}

  # --- optimal control, eqs (2.2.1)-(2.2.3): K from the continuous Riccati equation ---
  lqr:
    type: lqr.gain
    domain: continuous   # eq (2.2.1) is the continuous ARE; fastest pole 156 rad/s = 0.16 rad per 1 ms scan
    a: [[0, 0, 3.8603904, 0], [1, 0, 0, 0], [-6.1242116, 0, 0, 0], [0, 1, 0, 0]]   # eq (2.1.2) + the integral row
    b: [[0], [0], [139.33], [0]]                              # eq (2.1.2)'s 31.38 bar/s per V x 4.44 (HF valve)
    q: [[30, 0, 0, 0], [0, 300, 0, 0], [0, 0, 1, 0], [0, 0, 0, 5000]]
    r: [[0.04]]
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
    # The emulator's defaults (docs/plants.md): energy chambers, the MPYE-5-1/8-HF device valves,
    # SDE1 sensors, 50 N / 40 N seal friction per cylinder (assumed).

metrics:
  settle_2pct: {settling_time: plant.true_angle, target: 1.5707963267948966, band: 0.06283185307179587, from: 200 ms,
                doc: "s from the move's start until |true_angle - target| <= 2 % of 180 deg"}
  final_error: {final: err_abs.y, doc: "rad, |true_angle - target| at the end"}
  overshoot: {max: err_true.y, from: 200 ms, doc: "rad, largest true_angle - target (<= 0: none)"}
  valve_min: {min: u_sat.y, doc: "V, lowest valve command"}
  valve_max: {max: u_sat.y, doc: "V, highest valve command"}
  peak_rate: {max_abs: plant.true_rate, doc: "rad/s"}
