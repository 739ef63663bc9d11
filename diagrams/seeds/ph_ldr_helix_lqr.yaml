# The PH-LDR of seed 000 tracking the helix of §5.2 (the reference of ph_ldr_helix.yaml) on the
# corrected emulator, with the controller of ph_ldr_star_lqr.yaml (data/ph_ldr_axis_lqr.yaml:
# force-state LQR + 25 Hz, 5 V valve dither, axes 120 degrees apart; weights scored on the star
# and the helix together). The paper measured e_3D <= 6.1 mm; docs/seeds/ph_ldr.md, "On the
# corrected emulator", has what this controller reaches.
plcrt: 1
name: ph_ldr_helix_lqr
doc: PH-LDR helix (seed 000 §5.2), force-state LQR + 25 Hz valve dither per axis, on the corrected emulator
period: 1 ms
duration: 34 s

subsystems:
  axis: {include: data/ph_ldr_axis_lqr.yaml}

blocks:
  ref: {type: traj.helix, home: [0, 0, -0.6425], approach_time: 3 s, ramp_time: 1 s, doc: "Cartesian reference (eq 36), theta' ramped in and out over 1 s"}
  ik: {type: kin.delta_ik, in: ref.p, doc: "joint references rho_i (eq 9)"}
  rho: {type: signal.demux, sizes: [1, 1, 1], in: ik.q}
  q: {type: signal.demux, sizes: [1, 1, 1], in: robot.q}
  p: {type: signal.demux, sizes: [1, 1, 1, 1, 1, 1], in: robot.pressure, doc: "chamber pressures A1 B1 A2 B2 A3 B3 (SDE1)"}
  ax1: {type: axis, in: {rho: rho.y1, q: q.y1, pa: p.y1, pb: p.y2}}
  ax2: {type: axis, dith_ph: 2.0944, in: {rho: rho.y2, q: q.y2, pa: p.y3, pb: p.y4}}
  ax3: {type: axis, dith_ph: 4.1888, in: {rho: rho.y3, q: q.y3, pa: p.y5, pb: p.y6}}
  cmd: {type: signal.mux, sizes: [1, 1, 1], in: [ax1.v, ax2.v, ax3.v]}
  fk: {type: kin.delta_fk, in: robot.q, doc: "platform position from the encoders (eqs 12-15), for display"}
  err_true: {type: math.sum, signs: "+-", width: 3, in: [ref.p, robot.true_p], doc: "(ex, ey, ez) of eq 34, ground truth"}
  e3d: {type: math.norm, in: err_true.y, doc: "e_3D (eq 34)"}

io:
  robot:
    type: emulator.ph_ldr
    in: {valve_cmd: cmd.y}
    temperature: 24 degC
    seed: 1
    # The emulator's defaults (docs/plants.md), as in ph_ldr_star_lqr.yaml.

metrics:
  e3d_max: {max: e3d.y, from: 3 s}
  e1_max: {max_abs: rho.y1, minus: "robot.true_q[0]", from: 3 s}
  e2_max: {max_abs: rho.y2, minus: "robot.true_q[1]", from: 3 s}
  e3_max: {max_abs: rho.y3, minus: "robot.true_q[2]", from: 3 s}
  e3d_rms: {rms: e3d.y, from: 3 s}
