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
  # Gains in V/m, V/(m s), V s/m (error in m, PID output in V), retuned for the corrected plant
  # (MPYE-5-1/8-HF device valve at 700 l/min, 2 % overlap, energy chambers, SDE1, the module's
  # friction 50 / 35 N, 11.6 N s/m): a random search of PID + eq 31, then local random searches
  # over the base gains, eq 31, ge, gde, de_tau, the PID's tf and dkp / dki, scored by the worst
  # ratio of e_3D max to the paper's figure over star and helix at 24 and 28 degC, subject to
  # the NNPC excitation (ph_ldr_excitation.yaml) staying stable at 24 and 28 degC (about 1,750
  # candidates; docs/seeds/ph_ldr.md). On this plant the loop holds only near kp ~ 20 V/m
  # (4.4x the valve of the earlier tuning), so the eq (28) increments are small (dkp 0.0005,
  # dki 0.0013 per scan) and kp is bounded to [10, 30]: at dk* = 0.01 kp drifts past ~35 V/m
  # within the helix and the loop goes unstable (measured).
  # The scheduler is seed 000's eq (28): K(t) = K(t-1) + dK(e, de), dK from Tables 2-4 on an
  # output universe [-1, 1] scaled by dk* per scan.
  mode: incremental
  kp0: 17
  ki0: 8.948
  kd0: 0.9705
  ge: 176.5571
  gde: 12.58
  dkp: 0.0005
  dki: 0.0013
  dkd: 0
  kp_range: [10, 30]
  ki_range: [0, 1000]
  kd_range: [0, 5]
  de_tau: 2.7 ms
  net: ~
  # eq (31) pre-compensation (data collection and the linear ablation row): K1 on dTarget per
  # scan [V/m], K2 on d2Target [V s/m], offsets Vo,F > 5 V > Vo,N. Refitted for the 4.4x valve
  # (K1 5481 -> 1578) and the MPYE's 2 % overlap plus covered-land leakage (Vo 5 +- 0.094 ->
  # 5 +- 0.1685 V; the overlap alone is 0.1 V of command).
  k1: 1577.61
  k2: 1.0707
  vo_f: 5.1685
  vo_n: 4.8315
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
    tf: 3.9 ms
    u_min: -5
    u_max: 5
    anti_windup: clamping
  # DECISION: the temperature is held to the range the network was trained on (24 .. 28 degC,
  # seed 000 §5). Beyond it the 3-10-1 net extrapolates (some hidden neurons have biases near
  # 300): at 35 degC the star and the helix went unstable in every envelope corner with friction
  # x 0.7 or 7 bar and the larger valve (68 and 66 of 729; measured). Held, 35 degC runs as 28.
  nnpc: {type: nn.nnpc, net: $net, source: target, clamp_temperature: true, in: {temperature: $temp, target: $rho}}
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
