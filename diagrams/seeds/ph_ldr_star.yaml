# The PH-LDR of seed 000 (a linear delta robot on three horizontal rod-less cylinders) tracking
# the star loop of §5.1, in emulation.
#   reference: a 3 s fifth-order approach from the zero position (all sliders at mid-stroke,
#     platform at (0, 0, -64.25) cm) to P1 = (10, 0, -60) cm, then the five edges of eq (35),
#     S = 19 cm, 2 s each (Fig. 9): 13 s in all.
#   controller per axis: fuzzy-PID + NNPC (data/ph_ldr_axis.yaml, seed 000 Fig. 4), joint
#     references from the inverse kinematics (eq 9), the measured platform position from the
#     forward kinematics of the encoder positions (eqs 12-15), as on the rig's display.
#   metrics after the approach (3 s .. 13 s), all on the emulator's ground truth:
#     e3d_max = max e_3D(t) (eq 34) between the desired and the true platform position [m];
#     e1_max, e2_max, e3_max = max |rho_i - q_i| of the three axes [m].
#   The paper measured e_3D <= 6.5 mm and axis errors within 6.0 / 5.8 / 6.0 mm (§5.1, Figs 10, 13).
plcrt: 1
name: ph_ldr_star
doc: PH-LDR star loop (seed 000 §5.1), fuzzy-PID + NNPC per axis, on the emulated robot
period: 1 ms
duration: 13 s

subsystems:
  axis: {include: data/ph_ldr_axis.yaml}

blocks:
  ref: {type: traj.star, home: [0, 0, -0.6425], approach_time: 3 s, doc: "Cartesian reference (eq 35)"}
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
