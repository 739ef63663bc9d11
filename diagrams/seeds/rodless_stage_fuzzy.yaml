# Seed 002 §3.3: the Mamdani fuzzy position controller of the 1200 mm rod-less stage (Origa P210,
# 25 mm bore, 46 kg payload, 3.5 kgf static friction, current valve 0-300-500-600-800 mA, 12-bit
# DAC, 6 bar; seed 002 §3.1), a 100 -> 560 mm move (seed 002 Fig. 15: "the evolution of the
# position error from 460 to 0 mm").
#
# Paper's numbers: §3.3 prints none for this move. Fig. 15 is an image (lost in extraction); the
# text says the FLC "is quicker" than the non-linear (three-phase) controller "but has some
# oscillations". The three-phase controller reaches < 1 mm in 4 s for 0 -> 800 mm (§3.2), so our
# band for the shorter 460 mm move is settle_1mm <= 4 s, and overshoot <= 10 mm (our choice: "some
# oscillations", no number in the paper).
#
# Controller (seed 002 §3.3, Fig. 9): erropos = K_e e, varerropos = K_de de/dt, e = r - x (encoder);
# rule base diagrams/examples/fuzzy/seed002_position.fis (spline Z/Pi/S input terms, Fig. 13 rule
# table, min/min/max/centroid; its header lists the OCR fixes and the break points we chose),
# output 0..4096 DAC counts, 2048 = no flow.
# Decisions where the paper is silent or does not carry over (see docs/seeds/rodless_stage.md):
# - K_e: the paper normalises by the whole stroke (K = 1/46716 pulses = 1/1.2 m). On the emulator
#   that leaves the command inside the valve's closed zone (500-600 mA) plus the friction dead zone
#   for errors up to ~0.1 m: measured, the stage stops 45 mm short. We normalise by 0.106 m (K_e = 9.456 1/m,
#   tuned) - the paper's own rule "K_i = 1/|E_Mi|" with E_M the error range that matters near goal.
# - varerropos: "difference between the current and the final position errors" is read as the
#   error rate de/dt = -v (v from encoder differences, 15 ms low-pass), K_de = 7.41 s/m (tuned;
#   full universe at 135 mm/s).
# - Output mapping: u = command - 2048 counts about the valve's closed centre (550 mA = code 2252;
#   the emulator assumes 1 A full scale, where 2048 would be 500 mA, the edge of direction A), sign
#   flipped because a current below centre drives +x. The dither (50 Hz, 30 mA) is added by the
#   valve driver inside the emulator, so no valve.dither block here.
# - The paper gives the FLC no dead-zone term, but the emulated valve's closed zone (+-205 counts)
#   and the 34 N breakaway make a measured dead zone of about +-250 counts (open-loop constant
#   commands at 0.24 and 0.6 m of stroke: no motion at 240, motion at 252-260 counts). Without
#   compensation the loop overshoots 139 mm and limit-cycles by +-100 mm; valve.deadzone_comp
#   (seed 002 §3.2 DZl/DZr) adds it. DZ = 230 counts and v_th = 49 mm/s are tuned.
# EXTENSION (not in the paper; on by default, off with --set casc.value=0): within |e| < 7.69 mm the
# FLC hands over to the position -> force cascade of rodless_stage_three_phase.yaml (same blocks and
# numbers, see its header): F_d = K_x e + I - C_v v, u = sat(K_f g(x) (F_d - A (p_a - p_b))), valve
# closed while at rest within 0.6 mm. Why: the FLC alone meets its band at the nominal point only; its
# last stick-slip hop decides (docs/seeds/rodless_stage.md, "Sensitivity", "Robustness": 48 of 54
# moves of the robustness set miss 1 mm within 5 s; with the cascade 2 do, the 50 mm move
# 580 -> 530 mm at 35 degC). The FLC still drives every move to within 7.7 mm of the goal. The run is
# 6.5 s long so that settle_move can see long moves (the FLC tops at ~0.24 m/s); the paper's metrics
# keep their 0.5-5 s window.
# Metrics on ground truth (true_position), SI units.
plcrt: 1
name: rodless_stage_fuzzy
doc: Seed 002 §3.3 fuzzy controller (+ force cascade near the goal, switchable), 100 -> 560 mm on the emulated 1200 mm Origa P210 stage (46 kg).
period: 1 ms
duration: 6.5 s

blocks:
  ref:   {type: signal.step, time: 0.5 s, initial: 0.1, final: 0.56, doc: "100 -> 560 mm (seed 002 Fig. 15)"}
  err:   {type: math.sum, signs: +-, in: [ref.y, stage.position], doc: "e = r - x (seed 002 §3.3)"}
  xprev: {type: discrete.unit_delay, in: stage.position, initial: 0.1}
  dx:    {type: math.sum, signs: +-, in: [stage.position, xprev.y]}
  vraw:  {type: math.gain, k: 1000, in: dx.y, doc: "encoder difference / 1 ms"}
  vel:   {type: discrete.filter1, tau: 15 ms, in: vraw.y, doc: "velocity estimate (20 um encoder: 20 mm/s per count per ms)"}
  ke:    {type: math.gain, k: 9.456, in: err.y, doc: "K_erropos [1/m] (paper: 1/1.2 m, see header)"}
  kde:   {type: math.gain, k: -7.41, in: vel.y, doc: "K_varerropos [s/m]: varerropos = K de/dt = -K v"}
  flc:   {type: fuzzy.system, file: ../examples/fuzzy/seed002_position.fis, defuzz_mode: exact, in: {erropos: ke.y, varerropos: kde.y}, doc: "plcrt's own rendering of seed 002 §3.3, tuned with the continuous centroid: exact mode (the closed form of its spline and triangle outputs), not MATLAB's 101 samples"}
  mid:   {type: math.constant, value: 2048}
  urel:  {type: math.sum, signs: +-, in: [flc.command, mid.y], doc: "counts about no-flow, + = drive +x"}
  dzc:   {type: valve.deadzone_comp, DZl: -230, DZr: 230, v_th: 0.049, u_tol: 1, in: {u: urel.y, v: vel.y}, doc: "DZl/DZr of seed 002 §3.2 (measured dead zone, see header)"}
  centre: {type: math.constant, value: 2252, doc: "550 mA closed centre in 12-bit codes over 0-1 A"}
  # EXTENSION: near the goal the position -> force cascade (see header); casc.value = 0 switches it off.
  casc:  {type: math.constant, value: 1, doc: "1: extension on, 0: the FLC alone (paper)"}
  one:   {type: math.constant, value: 1}
  dp:    {type: math.sum, signs: +-, in: [stage.p_a, stage.p_b], doc: "p_a - p_b from the SDE1 sensors [Pa]"}
  dpf:   {type: discrete.filter1, tau: 2 ms, in: dp.y}
  fm:    {type: math.gain, k: 4.909e-4, in: dpf.y, doc: "piston force A (p_a - p_b) [N], 25 mm bore"}
  edb:   {type: math.dead_band, start: -0.000446, end: 0.000446, in: err.y, doc: "dead band +-0.446 mm [m]"}
  fint:  {type: discrete.integrator, gain: 411800, limited: true, lower: -24.8, upper: 24.8, in: edb.y, doc: "I [N]: K_i int(deadband e), +-24.8 N"}
  fkx:   {type: math.gain, k: 9285, in: err.y, doc: "K_x [N/m]"}
  fcv:   {type: math.gain, k: 2901, in: vel.y, doc: "C_v [N s/m]"}
  fd:    {type: math.sum, signs: ++-, in: [fkx.y, fint.y, fcv.y], doc: "force demand F_d [N]"}
  ferr:  {type: math.sum, signs: +-, in: [fd.y, fm.y]}
  gs:    {type: lookup.table1d, in: stage.position, doc: "g(x) = S(0.8 m)/S(x), S = 1/V_a + 1/V_b (chamber stiffness)",
          breakpoints: [0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.75, 0.9, 1.0, 1.1, 1.15, 1.18, 1.2],
          values: [0.121, 0.186, 0.279, 0.423, 0.671, 0.863, 1.048, 1.11, 1.048, 0.863, 0.671, 0.423, 0.279, 0.186, 0.121]}
  fkf0:  {type: math.gain, k: 1388, in: ferr.y, doc: "K_f [counts/N]"}
  fkf:   {type: math.product, ops: '***', in: [fkf0.y, gs.y, hold.y]}
  eabs:  {type: math.abs, in: err.y}
  efar:  {type: logic.compare_hysteresis, low: 0.0006, high: 0.0008, in: eabs.y, doc: "0 once |e| < 0.6 mm, 1 again above 0.8 mm"}
  vabs:  {type: math.abs, in: vel.y}
  vmov:  {type: logic.compare_hysteresis, low: 0.001, high: 0.003, in: vabs.y, doc: "1 while moving (|v| > 3 mm/s, until < 1 mm/s)"}
  hold:  {type: math.max, in: [efar.y, vmov.y], doc: "0 = hold: at rest within 0.6 mm, valve closed (held by stiction)"}
  far:   {type: logic.compare_hysteresis, low: 0.0070, high: 0.00769, in: eabs.y, doc: "1 beyond 7.69 mm (FLC), 0 within 7.0 mm (cascade)"}
  near:  {type: math.sum, signs: +-, in: [one.y, far.y]}
  cason: {type: math.product, ops: '**', in: [near.y, casc.y]}
  fsat:  {type: math.saturation, lower: -574.9, upper: 574.9, in: fkf.y, doc: "cascade command limit, as in the three-phase diagram"}
  ucas:  {type: logic.switch, threshold: 0.5, in: {on_true: fsat.y, control: cason.y, on_false: dzc.y}}
  code:  {type: math.sum, signs: +-, in: [centre.y, ucas.y], doc: "current below centre drives +x"}
  dac:   {type: valve.dac, bits: 12, v_min: 0, v_max: 1, direction: code_to_volts, in: code.y, doc: "code -> coil current [A]"}

io:
  stage:
    type: emulator.cylinder
    preset: origa_p210_1200      # 46 kg payload + 1 kg carriage (assumed), 3.5 kgf static friction
    valve: current5
    initial_position: 0.0833333333333   # 100 mm / 1200 mm
    encoder_resolution: 20 um           # seed 002: rotary encoder, 20 um accuracy
    in: {valve_cmd: dac.v_q}

metrics:
  settle_1mm: {settling_time: stage.true_position, from: 0.5, to: 5, target: 0.56, band: 0.001}
  overshoot: {max: stage.true_position, minus: ref.y, from: 0.5, to: 5}
  final_error: {final: stage.true_position, minus: ref.y}
  # settle_move measures against ref.y (the step command), so that test cases may change the move.
  settle_move: {settling_time: stage.true_position, minus: ref.y, from: 0.5, to: 6.5, target: 0, band: 0.001}
  x_min: {min: stage.true_position}
  x_max: {max: stage.true_position}
