# Seed 003's platform with the CCIARC of parallel_platform_cciarc.yaml on the harder emulator:
# the muscles on their MPYE valves (drive: valves: spool dynamics, overlap, the energy chamber
# model in each muscle's volume, seed 003 eqs (6)-(8)) with braid friction (hysteresis 5 %,
# assumed), instead of ideal pressure lags. The CCIARC's desired muscle pressures (its step two,
# the inverted force model) go to a pressure loop per muscle on the muscle pressure reading,
# which sets the valve (seed 003 closes this step through eqs (6)-(8) inverted, which the
# extraction lost; a PI per muscle stands for it here, its gains from a grid over kp and ki,
# docs/seeds/parallel_platform.md). Everything else, and the metrics, as
# parallel_platform_cciarc.yaml.
plcrt: 1
name: parallel_platform_cciarc_valves
doc: Seed 003 CCIARC on the platform with valve-driven muscles (MPYE, energy chambers, braid friction)
period: 1 ms          # seed 003 §5: dSPACE sampling period 1 ms
duration: 50 s        # five periods

subsystems:
  platform_reference:
    doc: "roll, pitch [rad], height [m] with derivatives: the sinusoids (mode 0) or a multi-sine (mode 1)"
    outputs: {p: p.y, v: v.y, a: a.y}
    blocks:
      mode: {type: math.constant, value: [0], doc: "0 = sinusoids (seed 003 §5, Fig. 4), 1 = multi-sine"}
      sine: {type: traj.sine, amplitude: [0.13962634, 0.13962634, 0.05], frequency: 0.1 Hz,
             phase: [0, 1.5707963, 0], offset: [0, 0, 0.55],
             doc: "8 deg roll, 8 deg pitch (90 deg ahead), 50 mm height about 0.55 m, period 10 s"}
      # Seed 003 Fig. 8 "pseudo random signal ... several sinusoidal signals in various periods"
      # (components lost). DECISION: traj.multisine's default periods 10, 5, 2, 1 s with 1/4 of
      # the sinusoids' amplitudes each (peaks <= 8 deg, 8 deg, 50 mm), seed 1; its period is 10 s,
      # so the metrics' last two periods stay 30-50 s. On it the muscles stay within
      # [0.498, 0.606] m. The start pose mismatch (initial_pose is the sinusoids' first pose) is
      # part of the run-in.
      ms: {type: traj.multisine, width: 3, seed: 1}
      ms_scale_p: {type: math.gain, in: ms.p, k: [[0.13962634, 0, 0], [0, 0.13962634, 0], [0, 0, 0.05]]}
      ms_offset: {type: math.constant, value: [0, 0, 0.55]}
      ms_p: {type: math.sum, width: 3, in: [ms_scale_p.y, ms_offset.y]}
      ms_v: {type: math.gain, in: ms.v, k: [[0.13962634, 0, 0], [0, 0.13962634, 0], [0, 0, 0.05]]}
      ms_a: {type: math.gain, in: ms.a, k: [[0.13962634, 0, 0], [0, 0.13962634, 0], [0, 0, 0.05]]}
      p: {type: logic.switch, width: 3, in: {on_true: ms_p.y, control: mode.y, on_false: sine.p}}
      v: {type: logic.switch, width: 3, in: {on_true: ms_v.y, control: mode.y, on_false: sine.v}}
      a: {type: logic.switch, width: 3, in: {on_true: ms_a.y, control: mode.y, on_false: sine.a}}

blocks:
  # ---- reference (task space, subsystem above) and its joint-space image --------------------
  ref: {type: platform_reference}
  jxd: {type: math.gain, in: ref.p, k: {include: tables/platform_J.yaml}, doc: "x_d = J X_d"}
  jvd: {type: math.gain, in: ref.v, k: {include: tables/platform_J.yaml}, doc: "v_d = J dX_d"}
  jad: {type: math.gain, in: ref.a, k: {include: tables/platform_J.yaml}, doc: "a_d = J ddX_d"}

  # ---- measurement: joint coordinates from the measured pose, velocity by filtered difference --
  jx: {type: math.gain, in: plant.pose, k: {include: tables/platform_J.yaml}, doc: "x = J X (measured)"}
  jx_prev: {type: discrete.unit_delay, in: jx.y, width: 3, initial: [0.55, 0.55, 0.55]}
  dx: {type: math.sum, signs: "+-", width: 3, in: [jx.y, jx_prev.y]}
  vraw: {type: math.gain, in: dx.y, k: 1000, width: 3, doc: "backward difference / 1 ms"}
  # DECISION: 2nd-order Butterworth at 25 Hz on the differenced length: quantisation of 1e-4 rad
  # (20 um at R) and 10 um per scan would otherwise be +-20 mm/s spikes; 25 Hz keeps the phase lag
  # at the 0.1 Hz reference below 0.1 deg.
  vf: {type: filter.butterworth, order: 2, fc: 25 Hz, width: 3, in: vraw.y}

  # ---- cross coupling, seed 003 eq (12) -------------------------------------------------------
  e: {type: math.sum, signs: "+-", width: 3, in: [jxd.y, jx.y], doc: "e = x_d - x (joint space)"}
  de: {type: math.sum, signs: "+-", width: 3, in: [jvd.y, vf.y]}
  # T: each muscle against its two neighbours, rows sum to 0 (seed 003 eq 12 text: "the sum of each
  # line is zero"). eta = 5 1/s (DECISION, tuned): the differential (roll/pitch) modes see
  # r = de + (lambda + 3 eta) e + 3 eta lambda integral(e); eta 10 gains nothing here (eM_roll
  # 0.0033 deg) and limit-cycles at muscle_damping 100 N s/m, eta 2 is a little worse (em_pitch
  # 0.0005 vs 0.0003 deg). cc.eta = 0 gives the coupling-free variants.
  cc: {type: adaptive.cross_coupling, in: {e: e.y, de: de.y}, form: integral, eta: 5,
       T: [[2, -1, -1], [-1, 2, -1], [-1, -1, 2]]}
  E: {type: signal.demux, sizes: [1, 1, 1], in: cc.E}
  dE: {type: signal.demux, sizes: [1, 1, 1], in: cc.dE}
  ad: {type: signal.demux, sizes: [1, 1, 1], in: jad.y}
  x: {type: signal.demux, sizes: [1, 1, 1], in: jx.y}
  v: {type: signal.demux, sizes: [1, 1, 1], in: vf.y}
  vd: {type: signal.demux, sizes: [1, 1, 1], in: jvd.y}

  # ---- ARC law per muscle (seed 003 eqs 13-18, 25-41), adaptive.arc_axis ---------------------
  # u is the joint force along +x_i (lengthening); the muscle pulls with F_i = -u_i. theta =
  # [M, B, Fc, d_n]: M = one third of plate + piston (eq 11 text: "one third of the total mass"),
  # B ~ muscle damping, d_n = the cylinder's push share net of gravity (p_N A_N - m g)/3 = 299 N at
  # 2 bar (seed 003 eq 3); RLS with forgetting, covariance bound (Gershgorin, eqs 38-41),
  # projection (eq 28) and rate limit (eq 29) on signals through a 3rd-order Butterworth (eq 34).
  # compensation: desired = DCARC (eq 16 text: "fc2 depending on reference trajectory was used in
  # practice"): phi uses v_d; with the measured v, B_hat v is positive velocity feedback and the
  # loop burst into 10 Hz limit cycles whenever B_hat rose (in an early tuning, ks 300, ki 1000,
  # forgetting 0.999: eM_roll 0.76 deg with measured v against 0.034 deg with v_d).
  # Gains (seed 003 gives no numbers; DECISION, tuned on the emulator, sequential runs):
  #   ks 200 N s/m, lambda 30 1/s: with the robust slope h^2/eps = 100 and M lambda ~ 110 the
  #     joint damping is ~410 N s/m and stiffness ~12 kN/m. ks 300 is no more accurate (eM_roll
  #     0.0030 vs 0.0033 deg) and limit-cycles at 10 Hz (2.6 deg) if the emulator's assumed muscle
  #     damping is 100 instead of 200 N s/m; ks 200 keeps that margin (0.0045 deg at 100 N s/m).
  #   ki 2000 N/m: integral feedback on r (the "I"); zero at ki/ks = 10 rad/s, 16x the 0.1 Hz
  #     reference, so the loop gain at the reference frequency is ~17x higher than without it.
  #   h 10 N, eps 1: robust term for the residual after compensation (a few N), slope 100 N s/m.
  #   gamma 100, |f_d| <= 100 N, 500 N/s: slow direct adaptation (eqs 25-27).
  #   forgetting 0.9999 (10 s memory = one period): 0.999 makes the RLS chase the cycle (B_hat
  #     swings by +-50 % every period; eM_roll 0.034 deg, em_z 0.037 mm), 1 forgets nothing
  #     (0.0035 deg, em_z 0.016 mm against 0.0033 deg, 0.0115 mm).
  #   u in [-3000, 0] N: a muscle can only pull (F_i >= 0); the path needs ~300 +- 60 N; 3 kN is
  #     below the 6 bar force at the mean length (3.7 kN at 0.55 m).
  # Deviation: the seed's regressor (eqs 32-33) describes the residual muscle force error by
  # polynomials of the muscle length; arc_axis has the fixed regressor [a, v, S(v), -1], so a
  # length-dependent force error is left to d_n, f_d, the integral and the robust term.
  arc1: {type: adaptive.arc_axis, coupled_error: true,
         in: {E: E.y1, dE: dE.y1, a_d: ad.y1, x: x.y1, v: v.y1, v_d: vd.y1}, compensation: desired,
         lambda: 30, ks: 200, ki: 2000, h: 10, eps: 1, gamma: 100, fd_min: -100, fd_max: 100,
         fd_rate: 500, theta0: [3.7, 200, 5, 299], theta_min: [1, 0, 0, 0], theta_max: [10, 1000, 50, 600],
         rate_max: [5, 200, 20, 200], p0: 100, forgetting: 0.9999, rho_max: 10000,
         filter_order: 3, filter_fc: 10 Hz, v_smooth: 5 mm/s, u_min: -3000 N, u_max: 0 N}
  arc2: {type: adaptive.arc_axis, coupled_error: true,
         in: {E: E.y2, dE: dE.y2, a_d: ad.y2, x: x.y2, v: v.y2, v_d: vd.y2}, compensation: desired,
         lambda: 30, ks: 200, ki: 2000, h: 10, eps: 1, gamma: 100, fd_min: -100, fd_max: 100,
         fd_rate: 500, theta0: [3.7, 200, 5, 299], theta_min: [1, 0, 0, 0], theta_max: [10, 1000, 50, 600],
         rate_max: [5, 200, 20, 200], p0: 100, forgetting: 0.9999, rho_max: 10000,
         filter_order: 3, filter_fc: 10 Hz, v_smooth: 5 mm/s, u_min: -3000 N, u_max: 0 N}
  arc3: {type: adaptive.arc_axis, coupled_error: true,
         in: {E: E.y3, dE: dE.y3, a_d: ad.y3, x: x.y3, v: v.y3, v_d: vd.y3}, compensation: desired,
         lambda: 30, ks: 200, ki: 2000, h: 10, eps: 1, gamma: 100, fd_min: -100, fd_max: 100,
         fd_rate: 500, theta0: [3.7, 200, 5, 299], theta_min: [1, 0, 0, 0], theta_max: [10, 1000, 50, 600],
         rate_max: [5, 200, 20, 200], p0: 100, forgetting: 0.9999, rho_max: 10000,
         filter_order: 3, filter_fc: 10 Hz, v_smooth: 5 mm/s, u_min: -3000 N, u_max: 0 N}
  u_arc: {type: signal.mux, sizes: [1, 1, 1], in: [arc1.u, arc2.u, arc3.u]}
  # Cylinder friction compensation by the Stribeck model of seed 003 eq (5) on the desired height
  # velocity (eq 16: compensation on the reference trajectory), shared equally by the three muscles
  # (J^T [1 1 1]/3 = [0 0 1]). DECISION: the offline-identified friction (seed 003 §2) is taken as
  # the emulator's assumed cylinder friction (20 N Coulomb, 50 N s/m, no Stribeck hump: Fs = Fc).
  # Evaluated at the velocity the plate will have when the force arrives, v_d + tau_v a_d
  # (tau_v = 50 ms valve lag, see L_p below): on the multi-sine em_z 0.12 mm instead of 0.19 mm.
  vz_d: {type: signal.selector, width: 3, indices: [2], in: ref.v}
  az_d: {type: signal.selector, width: 3, indices: [2], in: ref.a}
  az_lag: {type: math.gain, in: az_d.y, k: 0.05, doc: "tau_v a_d"}
  vz_p: {type: math.sum, in: [vz_d.y, az_lag.y]}
  fric: {type: adaptive.stribeck_comp, in: vz_p.y, Fs: 20 N, Fc: 20 N, vs: 10 mm/s, b: 50, v_eps: 1 mm/s,
         smoothing: tanh}
  fric3: {type: math.gain, in: fric.f, k: [[0.33333333], [0.33333333], [0.33333333]]}
  u_cc: {type: math.sum, width: 3, in: [u_arc.y, fric3.y], doc: "CCIARC joint forces"}

  # ---- PD, the plain contrast controller of seed 003 Fig. 6 (pd_mode.value = 1) ----------------
  # DECISION: PD on the joint errors, u = kp e + kd de + the nominal d_n (299 N: the static load a
  # PD designer would also feed forward), through the same force-to-pressure inversion.
  pd_mode: {type: math.constant, value: [0], doc: "1 = PD, 0 = CCIARC family"}
  pd_p: {type: math.gain, in: e.y, k: 12000, width: 3}
  pd_d: {type: math.gain, in: de.y, k: 400, width: 3}
  pd_bias: {type: math.constant, value: [-299, -299, -299]}
  u_pd: {type: math.sum, signs: "+++", width: 3, in: [pd_p.y, pd_d.y, pd_bias.y]}
  u: {type: logic.switch, width: 3, in: {on_true: u_pd.y, control: pd_mode.y, on_false: u_cc.y}}

  # ---- step two: desired muscle pressure from the force model, seed 003 eq (4) ----------------
  # Tondu-Lopez F = A0 p (a s^2 - b), s = 1 - k (L0 - L)/L0, with the offline-identified
  # coefficients (seed 003 §4.2: "coefficients in force model ... identified off-line"): here those
  # of the emulator's DMSP-40 fit (A0 = pi 20 mm^2, alpha0 = 25.3 deg, k = 1.446, L0 = 0.6 m).
  F: {type: math.gain, in: u.y, k: -1, width: 3, doc: "muscle tension F_i = -u_i"}
  # DECISION: the force model is inverted at the desired length advanced by the valve lag,
  # L_p = x_d + tau_v v_d, tau_v = 50 ms (the valves' step response, identified offline like the
  # force model; the emulator's tau_muscle): the pressure commanded now is reached ~tau_v later,
  # when the muscle is near x_d(t + tau_v). Inverting at the measured length instead cancels the
  # muscle's own stiffness and feeds quantisation noise through; at the un-advanced x_d the lag
  # leaves a length-dependent apparent damping F tau_v g'/g (100-400 N s/m here) that the RLS
  # chases around the cycle (eM_roll 0.014 deg without both advances, 0.003 deg with them).
  vd_lag: {type: math.gain, in: jvd.y, k: 0.05, width: 3, doc: "tau_v v_d"}
  L_p: {type: math.sum, width: 3, in: [jxd.y, vd_lag.y]}
  s_lin: {type: math.gain, in: L_p.y, k: 2.41, width: 3, doc: "k/L0 * L"}
  s_off: {type: math.constant, value: [-0.446, -0.446, -0.446], doc: "1 - k"}
  s: {type: math.sum, width: 3, in: [s_lin.y, s_off.y]}
  s2: {type: math.product, ops: "**", width: 3, in: [s.y, s.y]}
  g_a: {type: math.gain, in: s2.y, k: 0.016869128, width: 3, doc: "A0 a s^2 [m^2]"}
  g_b: {type: math.constant, value: [0.0068796797, 0.0068796797, 0.0068796797], doc: "A0 b [m^2]"}
  g: {type: math.sum, signs: "+-", width: 3, in: [g_a.y, g_b.y]}
  # DECISION: the effective area is floored at 3e-4 m^2 (about 23 % contraction) so the inversion
  # stays finite near the muscles' 25 % limit; the trajectory keeps them above 1.3e-3 m^2.
  g_min: {type: math.constant, value: [3.0e-4, 3.0e-4, 3.0e-4]}
  g_pos: {type: math.max, inputs: 2, width: 3, in: [g.y, g_min.y]}
  p_d: {type: math.product, ops: "*/", width: 3, in: [F.y, g_pos.y], doc: "p_d = F / (A0 (a s^2 - b))"}
  p_m: {type: math.saturation, in: p_d.y, lower: 0, upper: 6.0e5, width: 3, doc: "0..6 bar gauge (DMSP-40)"}
  # Cylinder: seed 003 §2 eq (9): "the set value of the proportional [pressure valve] remained still
  # while the parallel platform was moving". DECISION: 2 bar (muscle pressures 0.25..2.3 bar).
  p_cyl: {type: math.constant, value: [2.0e5]}
  # --- the pressure loop per muscle (beyond the paper's text: its eqs (6)-(8) are lost) ---
  p_meas: {type: signal.demux, sizes: [1, 1, 1, 1], in: plant.pressure, doc: "muscle 1..3 and cylinder gauge pressures [Pa]"}
  p_des: {type: signal.demux, sizes: [1, 1, 1], in: p_m.y}
  pl1: {type: control.pid, in: {r: p_des.y1, y: p_meas.y1}, kp: 8.0e-5, ki: 1.6e-3, kd: 0, u_min: -5, u_max: 5, anti_windup: clamping,
        doc: "valve volts about the 5 V centre per Pa of pressure error"}
  pl2: {type: control.pid, in: {r: p_des.y2, y: p_meas.y2}, kp: 8.0e-5, ki: 1.6e-3, kd: 0, u_min: -5, u_max: 5, anti_windup: clamping}
  pl3: {type: control.pid, in: {r: p_des.y3, y: p_meas.y3}, kp: 8.0e-5, ki: 1.6e-3, kd: 0, u_min: -5, u_max: 5, anti_windup: clamping}
  p_loop: {type: signal.mux, sizes: [1, 1, 1], in: [pl1.u, pl2.u, pl3.u]}
  v_mid: {type: math.constant, value: [5, 5, 5]}
  v_sum: {type: math.sum, signs: "++", width: 3, in: [v_mid.y, p_loop.y]}
  v_cmd: {type: math.saturation, lower: 0, upper: 10, width: 3, in: v_sum.y, doc: "MPYE 0..10 V"}

  # ---- monitor (display only: NOT read by any controller block) ------------------------------
  # Reference and ground truth in deg / mm, for `plcrt sim --plot` and tools/plot_trace.py: one
  # panel per axis (y[0] reference, y[1] actual) and the errors actual - reference.
  mon_ref: {type: math.gain, in: ref.p, k: [[57.2957795, 0, 0], [0, 57.2957795, 0], [0, 0, 1000]]}
  mon_act: {type: math.gain, in: plant.true_pose, k: [[57.2957795, 0, 0], [0, 57.2957795, 0], [0, 0, 1000]]}
  mon_both: {type: signal.mux, sizes: [3, 3], in: [mon_ref.y, mon_act.y]}
  roll_deg: {type: signal.selector, width: 6, indices: [0, 3], in: mon_both.y, doc: "[reference, actual]"}
  pitch_deg: {type: signal.selector, width: 6, indices: [1, 4], in: mon_both.y, doc: "[reference, actual]"}
  height_mm: {type: signal.selector, width: 6, indices: [2, 5], in: mon_both.y, doc: "[reference, actual]"}
  mon_err: {type: math.sum, signs: "+-", width: 3, in: [mon_act.y, mon_ref.y]}
  error_deg: {type: signal.selector, width: 3, indices: [0, 1], in: mon_err.y, doc: "[roll, pitch]"}
  error_mm: {type: signal.selector, width: 3, indices: [2], in: mon_err.y, doc: "height"}

io:
  plant:
    type: emulator.muscle_platform
    # the defaults: drive: valves (MPYE, energy chambers), braid friction (hysteresis) 5 %
    in: {valve_cmd: v_cmd.y, cylinder_pressure_cmd: p_cyl.y}
    initial_pose: [0, 0.13962634, 0.55]

metrics:
  # seed 003 eq (42): max and mean |error| over the last two periods, on the emulator's ground truth
  eM_roll:  {max_abs: "plant.true_pose[0]", minus: "ref.p[0]", from: 30 s, to: 50 s}
  eM_pitch: {max_abs: "plant.true_pose[1]", minus: "ref.p[1]", from: 30 s, to: 50 s}
  eM_z:     {max_abs: "plant.true_pose[2]", minus: "ref.p[2]", from: 30 s, to: 50 s}
  em_roll:  {mean_abs: "plant.true_pose[0]", minus: "ref.p[0]", from: 30 s, to: 50 s}
  em_pitch: {mean_abs: "plant.true_pose[1]", minus: "ref.p[1]", from: 30 s, to: 50 s}
  em_z:     {mean_abs: "plant.true_pose[2]", minus: "ref.p[2]", from: 30 s, to: 50 s}
