# The PH-LDR star of seed 000 (ph_ldr_star.yaml) as one controller of four
# runtimes: this coordinator (the star trajectory and the inverse kinematics, eq 9) and one
# runtime per axis (ph_ldr_star_dds_axis1..3.yaml: fuzzy-PID + NNPC, seed 000 Fig. 4), the signals
# carried by dds.publish / dds.subscribe.
#   The emulated robot is one coupled mechanism (three sliders on one platform), so it is
#   attached here; on the rig each axis runtime would own its valve and encoder. Each axis
#   computes its valve command from this runtime's scan k and sends it back, which the robot
#   takes at scan k + 1: the loop has one scan more than in one process (as over CAN, where a
#   TPDO answers the previous SYNC). The single-process equivalent is the seed diagram with a
#   unit delay on the valve commands (tests/dds/distributed_test.cpp runs both).
#   Run it: four `plcrt run` (real time; the deadlines of the subscribers watch the links), or
#   four `plcrt sim` with `--set v1.wait=10s ...` for a lockstep, deterministic run; see
#   docs/dds.md, "Distributed diagrams".
#   Metrics: those of the seed diagram, here where the robot's ground truth is.
plcrt: 1
name: ph_ldr_star_coordinator
doc: PH-LDR star (seed 000 §5.1), coordinator of a four-runtime controller (trajectory, IK, the robot)
period: 1 ms
duration: 13 s

blocks:
  ref: {type: traj.star, home: [0, 0, -0.6425], approach_time: 3 s, doc: "Cartesian reference (eq 35)"}
  ik: {type: kin.delta_ik, in: ref.p, doc: "joint references rho_i (eq 9)"}
  rho: {type: signal.demux, sizes: [1, 1, 1], in: ik.q}
  kelvin: {type: math.constant, value: [273.15]}
  temp_c: {type: math.sum, signs: "+-", in: [robot.temperature, kelvin.y], doc: "NNPC input in degC (as trained)"}
  joint: {type: signal.mux, sizes: [3, 3, 1], in: [ik.q, robot.q, temp_c.y], doc: "what the axes need: rho (3), q (3), temperature"}
  cmd: {type: signal.mux, sizes: [1, 1, 1], in: [v1.values, v2.values, v3.values], doc: "the axes' valve commands, one scan old"}
  fk: {type: kin.delta_fk, in: robot.q, doc: "platform position from the encoders (eqs 12-15), for display"}
  err_true: {type: math.sum, signs: "+-", width: 3, in: [ref.p, robot.true_p], doc: "(ex, ey, ez) of eq 34, ground truth"}
  e3d: {type: math.norm, in: err_true.y, doc: "e_3D (eq 34)"}

io:
  robot:
    type: emulator.ph_ldr
    in: {valve_cmd: cmd.y}
    temperature: 24 degC
    seed: 1
    # As ph_ldr_star.yaml (docs/seeds/ph_ldr.md): the emulator's defaults.
  # Before an axis's first command, and when its link fails: the valve's closed centre. An axis
  # whose command is older than 10 ms (10 scans; the star's sliders move at most ~1 mm in that
  # time) faults the controller: the robot's valves go to their safe 5 V.
  to_axes: {type: dds.publish, topic: ph_ldr_star_joint, width: 7, deadline: 10 ms, in: {values: joint.y}}
  v1: {type: dds.subscribe, topic: ph_ldr_star_v1, deadline: 10 ms, initial: [5], fault_policy: fault}
  v2: {type: dds.subscribe, topic: ph_ldr_star_v2, deadline: 10 ms, initial: [5], fault_policy: fault}
  v3: {type: dds.subscribe, topic: ph_ldr_star_v3, deadline: 10 ms, initial: [5], fault_policy: fault}

metrics:
  e3d_max: {max: e3d.y, from: 3 s}
  e1_max: {max_abs: rho.y1, minus: "robot.true_q[0]", from: 3 s}
  e2_max: {max_abs: rho.y2, minus: "robot.true_q[1]", from: 3 s}
  e3_max: {max_abs: rho.y3, minus: "robot.true_q[2]", from: 3 s}
  e3d_rms: {rms: e3d.y, from: 3 s}
