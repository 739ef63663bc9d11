# Data collection for the NNPC of seed 000 §4.2 / §5: the PH-LDR under the fuzzy-PID loop with
# the linear pre-compensation of eq (31) (precomp = 1) tracks a seeded pseudo-random Cartesian
# multi-sine around (0, 0, -62) cm, faded in over 3 s. tools/train_nnpc.sh runs it at
# 24, 25, 26, 27 and 28 degC (seed 000 §5: "between 24 and 28 degC, with an interval of one
# degree"), traces per axis [temperature degC, dTarget (eq 27), d2Target (eq 30), applied valve
# voltage] and trains one 3-10-1 network per axis with `plcrt nn train` (half train, half
# test). The multi-sine (periods 10, 4 and 2 s, |v| up to ~0.15 m/s) is not the star or the helix,
# so the networks are tested on trajectories they were not trained on.
plcrt: 1
name: ph_ldr_excitation
doc: PH-LDR NNPC training data (seed 000 §5), fuzzy-PID + linear pre-compensation on a multi-sine
period: 1 ms
duration: 60 s

subsystems:
  axis: {include: data/ph_ldr_axis.yaml}

blocks:
  ms: {type: traj.multisine, width: 3, amplitudes: [0.03, 0.02, 0.012], frequencies: [0.15, 0.4, 0.8], seed: 7}
  ms_scaled: {type: math.gain, k: [[1, 0, 0], [0, 1, 0], [0, 0, 0.7]], in: ms.p}
  fade_ramp: {type: signal.ramp, slope: 0.3333333333333333}
  fade: {type: math.saturation, lower: 0, upper: 1, in: fade_ramp.y}
  fade3: {type: signal.mux, sizes: [1, 1, 1], in: [fade.y, fade.y, fade.y]}
  dev: {type: math.product, ops: "**", width: 3, in: [fade3.y, ms_scaled.y]}
  home: {type: math.constant, value: [0, 0, -0.62], doc: "centre of the excitation, where the robot starts"}
  ref_p: {type: math.sum, signs: "++", width: 3, in: [home.y, dev.y]}
  ik: {type: kin.delta_ik, in: ref_p.y, doc: "joint references rho_i (eq 9)"}
  rho: {type: signal.demux, sizes: [1, 1, 1], in: ik.q}
  q: {type: signal.demux, sizes: [1, 1, 1], in: robot.q}
  kelvin: {type: math.constant, value: [273.15]}
  temp_c: {type: math.sum, signs: "+-", in: [robot.temperature, kelvin.y], doc: "NNPC input in degC (as trained)"}
  precomp: {type: math.constant, value: [1], doc: "pre-compensation: 2 NNPC, 1 linear eq (31), 0 none (ablation)"}
  ax1: {type: axis, in: {rho: rho.y1, q: q.y1, temp: temp_c.y, precomp: precomp.y}, net: {include: data/nnpc_axis1.yaml}}
  ax2: {type: axis, in: {rho: rho.y2, q: q.y2, temp: temp_c.y, precomp: precomp.y}, net: {include: data/nnpc_axis2.yaml}}
  ax3: {type: axis, in: {rho: rho.y3, q: q.y3, temp: temp_c.y, precomp: precomp.y}, net: {include: data/nnpc_axis3.yaml}}
  rho_prev: {type: discrete.unit_delay, width: 3, initial: [0.313968501984006], in: ik.q}
  dtarget: {type: math.sum, signs: "+-", width: 3, in: [ik.q, rho_prev.y], doc: "dTarget = rho(t) - rho(t - Ts) (eq 27)"}
  d2target: {type: discrete.derivative, width: 3, in: dtarget.y, doc: "d2Target = (dTarget(t) - dTarget(t - Ts))/Ts (eq 30)"}
  dt_: {type: signal.demux, sizes: [1, 1, 1], in: dtarget.y}
  d2t_: {type: signal.demux, sizes: [1, 1, 1], in: d2target.y}
  cmd: {type: signal.mux, sizes: [1, 1, 1], in: [ax1.v, ax2.v, ax3.v]}
  fk: {type: kin.delta_fk, in: robot.q, doc: "platform position from the encoders (eqs 12-15), for display"}
  err_true: {type: math.sum, signs: "+-", width: 3, in: [ref_p.y, robot.true_p], doc: "(ex, ey, ez) of eq 34, ground truth"}
  e3d: {type: math.norm, in: err_true.y, doc: "e_3D (eq 34)"}

io:
  robot:
    type: emulator.ph_ldr
    in: {valve_cmd: cmd.y}
    temperature: 24 degC
    seed: 1
    initial_p: [0, 0, -0.62]
    # The emulator's defaults (docs/plants.md, "Chambers, valves, friction and sensors"): the
    # rig's valve, the MPYE-5-1/8-HF of seed 000 (device model, 700 l/min, 2 % overlap), energy
    # chambers, SDE1 pressure sensors, and the module's own friction (50 N / 35 N, 11.6 N s/m).

metrics:
  e3d_max: {max: e3d.y, from: 3 s}
  e3d_rms: {rms: e3d.y, from: 3 s}
