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
# The 1 mm result is sensitive to the gains (docs/seeds/rodless_stage.md, "Sensitivity").
# Metrics on ground truth (true_position), SI units.
plcrt: 1
name: rodless_stage_fuzzy
doc: Seed 002 §3.3 fuzzy controller, 100 -> 560 mm on the emulated 1200 mm Origa P210 stage (46 kg).
period: 1 ms
duration: 5 s

blocks:
  ref:   {type: signal.step, time: 0.5 s, initial: 0.1, final: 0.56, doc: "100 -> 560 mm (seed 002 Fig. 15)"}
  err:   {type: math.sum, signs: +-, in: [ref.y, stage.position], doc: "e = r - x (seed 002 §3.3)"}
  xprev: {type: discrete.unit_delay, in: stage.position, initial: 0.1}
  dx:    {type: math.sum, signs: +-, in: [stage.position, xprev.y]}
  vraw:  {type: math.gain, k: 1000, in: dx.y, doc: "encoder difference / 1 ms"}
  vel:   {type: discrete.filter1, tau: 15 ms, in: vraw.y, doc: "velocity estimate (20 um encoder: 20 mm/s per count per ms)"}
  ke:    {type: math.gain, k: 9.456, in: err.y, doc: "K_erropos [1/m] (paper: 1/1.2 m, see header)"}
  kde:   {type: math.gain, k: -7.41, in: vel.y, doc: "K_varerropos [s/m]: varerropos = K de/dt = -K v"}
  flc:   {type: fuzzy.system, file: ../examples/fuzzy/seed002_position.fis, in: {erropos: ke.y, varerropos: kde.y}}
  mid:   {type: math.constant, value: 2048}
  urel:  {type: math.sum, signs: +-, in: [flc.command, mid.y], doc: "counts about no-flow, + = drive +x"}
  dzc:   {type: valve.deadzone_comp, DZl: -230, DZr: 230, v_th: 0.049, u_tol: 1, in: {u: urel.y, v: vel.y}, doc: "DZl/DZr of seed 002 §3.2 (measured dead zone, see header)"}
  centre: {type: math.constant, value: 2252, doc: "550 mA closed centre in 12-bit codes over 0-1 A"}
  code:  {type: math.sum, signs: +-, in: [centre.y, dzc.y], doc: "current below centre drives +x"}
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
