# The PH-LDR of seed 000 tracking the helical circular trajectory of §5.2 (eq 36), in emulation.
#   reference: a 3 s fifth-order approach from the zero position (platform at (0, 0, -64.25) cm)
#     to the helix start (0, 10, -65) cm, then the helix: radius gamma = 10 cm about the z axis,
#     theta from 0 to 10 pi in steps of dtheta = pi/300, z from -65 to -60 cm. The paper gives no
#     time per step: traj.helix assumes 10 ms (3000 steps, 30 s, 0.105 m/s along the circle); its
#     dz = 1/50 mm per step would climb 6 cm, not the stated 5, so z is interpolated to end at
#     -60 cm. 33 s in all.
#   controller: as ph_ldr_star.yaml (fuzzy-PID + NNPC per axis, data/ph_ldr_axis.yaml).
#   metrics after the approach (3 s .. 33 s), on the emulator's ground truth: e3d_max (eq 34),
#     e1_max, e2_max, e3_max [m]. The paper: e_3D <= 6.1 mm, axes within 6 / 7 / 7 mm (§5.2,
#     Figs 15, 18).
plcrt: 1
name: ph_ldr_helix
doc: PH-LDR helix (seed 000 §5.2), fuzzy-PID + NNPC per axis, on the emulated robot
period: 1 ms
duration: 34 s

subsystems:
  axis: {include: data/ph_ldr_axis.yaml}

blocks:
  ref: {type: traj.helix, home: [0, 0, -0.6425], approach_time: 3 s, ramp_time: 1 s, doc: "Cartesian reference (eq 36), theta' ramped in and out over 1 s"}
  ik: {type: kin.delta_ik, in: ref.p, doc: "joint references rho_i (eq 9)"}
  rho: {type: signal.demux, sizes: [1, 1, 1], in: ik.q}
  q: {type: signal.demux, sizes: [1, 1, 1], in: robot.q}
  kelvin: {type: math.constant, value: [273.15]}
  temp_c: {type: math.sum, signs: "+-", in: [robot.temperature, kelvin.y], doc: "NNPC input in degC (as trained)"}
  precomp: {type: math.constant, value: [2], doc: "pre-compensation: 2 NNPC, 1 linear eq (31), 0 none (ablation)"}
  ax1: {type: axis, in: {rho: rho.y1, q: q.y1, temp: temp_c.y, precomp: precomp.y}, net: {include: data/nnpc_axis1.yaml}}
  ax2: {type: axis, in: {rho: rho.y2, q: q.y2, temp: temp_c.y, precomp: precomp.y}, net: {include: data/nnpc_axis2.yaml}}
  ax3: {type: axis, in: {rho: rho.y3, q: q.y3, temp: temp_c.y, precomp: precomp.y}, net: {include: data/nnpc_axis3.yaml}}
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
    # The emulator's defaults (docs/plants.md, "Chambers, valves, friction and sensors"): the
    # rig's valve, the MPYE-5-1/8-HF of seed 000 (device model, 700 l/min, 2 % overlap), energy
    # chambers, SDE1 pressure sensors, and the module's own friction (50 N / 35 N, 11.6 N s/m).

metrics:
  e3d_max: {max: e3d.y, from: 3 s}
  e1_max: {max_abs: rho.y1, minus: "robot.true_q[0]", from: 3 s}
  e2_max: {max_abs: rho.y2, minus: "robot.true_q[1]", from: 3 s}
  e3_max: {max_abs: rho.y3, minus: "robot.true_q[2]", from: 3 s}
  e3d_rms: {rms: e3d.y, from: 3 s}
