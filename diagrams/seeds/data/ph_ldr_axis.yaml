# One axis of the PH-LDR controller of seed 000 Fig. 4, written once and instantiated for the
# three rod-less cylinders by ph_ldr_star.yaml, ph_ldr_helix.yaml and ph_ldr_excitation.yaml.
#   e = rho - q (eq 26); de/dt by a filtered difference; fuzzy gain scheduling of kp, ki, kd
#   (§4.1, eq 28, Tables 2-4); PID on the scheduled gains; NNPC pre-compensation V_NNPC from
#   temperature, dTarget (eq 27) and d2Target (eq 30) (§4.2, Fig. 6); valve command
#   V = V_NNPC + u_PID clamped to the MPYE's 0..10 V.
# Input `precomp` selects the pre-compensation: 2 = NNPC (the paper's controller), 1 = the
# direction-dependent linear pre-compensation of eq (31) (used to collect the NNPC's training
# data, tools/train_nnpc.sh), 0 = none, the valve's median 5 V (the "fuzzy-PID alone" and "PID
# alone" rows of the ablation). With dkp = dki = dkd = 0 the fuzzy scheduler leaves the gains at
# kp0, ki0, kd0 (plain PID).
doc: fuzzy-PID + NNPC position loop of one PH-LDR axis (seed 000 §4)
inputs: [rho, q, temp, precomp]
outputs: {v: sat.y, e: err.y, u_pid: pid.u, v_pc: ff.y, kp: gains.kp, ki: gains.ki, kd: gains.kd}
params:
  # Gains in V/m, V/(m s), V s/m (error in m, PID output in V). The base gains K0 were tuned on
  # the emulated rig (a Nelder-Mead search of PID + eq 31 on the star, then a random search over
  # star and helix at 24 and 28 degC; docs/seeds/ph_ldr.md). The scheduler is seed 000's eq (28):
  # K(t) = K(t-1) + dK(e, de), dK from Tables 2-4 on an output universe [-1, 1] scaled by dk*
  # per scan. At 1 kHz the increments must be small: dk* = 0.01 moves kp by at most 10 V/m per
  # second (kp drifts 125 -> 132 over the 34 s helix); dk* >= 0.5 drove the gains to their bounds
  # within a second (e_3D 28..55 mm, measured). mode: absolute (K = K0 + dK) is the alternative.
  mode: incremental
  kp0: 125
  ki0: 42
  kd0: 1.13
  ge: 300
  gde: 10
  dkp: 0.01
  dki: 0.01
  dkd: 0
  kp_range: [20, 300]
  ki_range: [0, 1000]
  kd_range: [0, 5]
  de_tau: 5 ms
  net: ~
  # eq (31) pre-compensation (data collection and the linear ablation row): K1 on dTarget per
  # scan [V/m], K2 on d2Target [V s/m], offsets Vo,F > 5 V > Vo,N.
  k1: 5481
  k2: 1
  vo_f: 5.094
  vo_n: 4.906
blocks:
  err: {type: math.sum, signs: "+-", in: [$rho, $q], doc: "e_i = rho_i - q_i (eq 26)"}
  de: {type: discrete.derivative, tau: $de_tau, in: err.y, doc: "de_i/dt, filtered against encoder quantization"}
  gains:
    type: fuzzy.pid_gains
    in: {e: err.y, de: de.y}
    mode: $mode
    kp0: $kp0
    ki0: $ki0
    kd0: $kd0
    ge: $ge
    gde: $gde
    dkp_max: $dkp
    dki_max: $dki
    dkd_max: $dkd
    kp_range: $kp_range
    ki_range: $ki_range
    kd_range: $kd_range
  pid:
    type: control.pid
    gain_inputs: true
    in: {r: $rho, y: $q, kp: gains.kp, ki: gains.ki, kd: gains.kd}
    tf: 5 ms
    u_min: -5
    u_max: 5
    anti_windup: clamping
  nnpc: {type: nn.nnpc, net: $net, source: target, in: {temperature: $temp, target: $rho}}
  median: {type: math.constant, value: [5], doc: "MPYE median voltage: no flow"}
  linpc:
    type: nn.linear_precomp
    in: {target: $rho}
    k1_f: $k1
    k1_n: $k1
    k2_f: $k2
    k2_n: $k2
    vo_f: $vo_f
    vo_n: $vo_n
    at_rest: median
  lin_or_none: {type: logic.switch, threshold: 0.5, in: {on_true: linpc.v, control: $precomp, on_false: median.y}}
  ff: {type: logic.switch, threshold: 1.5, in: {on_true: nnpc.v, control: $precomp, on_false: lin_or_none.y}}
  sum: {type: math.sum, signs: "++", in: [ff.y, pid.u]}
  sat: {type: math.saturation, lower: 0, upper: 10, in: sum.y, doc: "MPYE command range 0..10 V"}
