# Seed 002 §3.2 three-phase position controller on the 1200 mm rod-less stage of §3.1, run on the
# energy chamber model (`polytropic: energy` on the stage: the gas temperature of each chamber as a
# state, the first law for an open chamber, convective heat to the wall; docs/plants.md, Chambers).
# Same plant, period, moves and metrics as diagrams/seeds/rodless_stage_three_phase.yaml; only the
# controller differs (three changes, each switchable, listed under "RETUNED FOR THE ENERGY MODEL").
# Moves: 0 -> 800 mm at t = 0 (seed 002 Fig. 7), 800 -> 30 mm at t = 6 s (Fig. 8).
# Paper: error below 1 mm after 4 s (0 -> 800 mm) and after 3.3 s (800 -> 30 mm).
#
# RETUNED FOR THE ENERGY MODEL (why the Richer-Hurmuzlu tuning below is not enough):
# 1. C_v = 2000 N s/m (was 2901). With the fixed exponents of Richer & Hurmuzlu the exhausting
#    chamber is isothermal (n = 1.0); in the energy model both chambers are near-adiabatic on the
#    0.1 s time scale of the final approach (the wall heat, h = 10-100 W/m^2 K, hardly matters
#    there), so the force rate per valve opening, dF/dt ~ n p A / V, and the chamber stiffness
#    n p A^2 / V are up to 1.4x higher, most of all in the short chamber A at the 30 mm goal. The
#    damping loop C_v/m (2901/47 = 62 1/s) closed through the force loop, whose spool takes ~20 ms to
#    reverse (plus the SDE1 3 ms lag and the 2 ms filter), then has no phase margin left: with the
#    old C_v the 800 -> 30 mm move ends in a relay limit cycle, u = +-574.9 counts at ~7 Hz,
#    28.1-31.7 mm (measured; the adiabatic model does the same, 99 % of the time saturated; the
#    Richer-Hurmuzlu model 17 %). Its metric of 3.97 s is a passage through the band, not a settling.
#    C_v 1750-2250 all give 72/72 (below); 1500 and 2901 do not.
# 2. Velocity-dependent braking point, x_lead = x + T_b v with T_b = 20 ms, fed to the three-phase
#    law as its position (the cascade and the metrics keep the encoder's x). The near-adiabatic gas
#    also makes phase 1 faster (peak 0.71 m/s against 0.60 m/s on the old model for 800 -> 30 mm);
#    the fixed 50 mm brake band (seed 002 §3.2) is then entered too late in the soft mid-stroke
#    (900 -> 600 mm at 35 degC + 10 kg: overshoot 76 mm and a ~1 Hz oscillation). With the lead the
#    phases switch on the predicted error e - T_b v: the brake starts T_b v earlier (12-14 mm at
#    0.6-0.7 m/s), nothing changes at rest. T_b 10-30 ms all give 72/72.
# 3. Force hold at rest: while the stage rests in the 0.6 mm hold window the valve is closed, but
#    the emulated current valve's closed centre is not leak-free; in the small chamber A at 30 mm this raises the
#    piston force by ~70 N in 0.8 s (measured on the energy model with h = 30 and 0 W/m^2 K and on
#    isothermal chambers alike, so it is the leak, not the gas returning to wall temperature), past
#    the 34 N breakaway, and the stage slips out of
#    the 1 mm band seconds after it settled (800 -> 30 mm at 15 degC: 4.02 s without it, 2.58 s
#    with it). While holding, once |A (p_a - p_b)| > 30 N, a short pulse u = -K_h g(x) F
#    (K_h = 1000 counts/N, limited to +-400 counts, i.e. just past the +-205-count closed zone) brings
#    the force back below 5 N; at the 30 mm goal one ~40 ms pulse every ~0.6 s, none at 800 mm.
# Measured on this model (docs/seeds/rodless_stage.md, "Robustness": 6 move pairs x 15/20/35 degC x
# 46/56 kg, bound 1 mm by 5 s): 72 of 72 moves (worst 4.17 s; the previous tuning: 70 of 72, the
# paper's law: 22 of 72); the validation set 36 of 36 (worst 3.53 s), also with noise seed 7 and
# with 5.5 / 6.5 bar. Paper's moves: 3.00 s (paper 4 s) and 2.56 s (paper 3.3 s); overshoot 0.9 mm.
# On the Richer-Hurmuzlu model the same controller gives 3.53 s / 2.92 s and 72 of 72.
# Not reached: the uncertainty envelope (tools/sweep_envelope.sh grid, 243 samples) still has 78
# samples whose 0 -> 800 mm move does not settle within its 6 s (previous tuning: 86); the way down
# 1 (previous: 42). The misses are friction x1.3 (the stage sticks 1.6 mm short: K_x e + I with
# |I| <= 24.8 N is below the 44.6 N breakaway; +-32 N cures these, 54 left) and friction x0.7 (a
# +-7 mm relay limit cycle of the cascade at mid-stroke, where the force rate is slowest).
# Ablation (--set): fcv.k=2901 tlead.k=0 fhk.k=0 is the previous tuning on this model.
#
# The law and the phase-3 force cascade as tuned on the Richer-Hurmuzlu model (C_v there 2901):
#
# Law (seed 002 §3.2, control.three_phase): e = r - x (encoder), u(k) = K1 e(k-1) + DZ for
# |e| > e1; K2 e(k-1) + br(k) + DZ, br = -K_br v, for e2 <= |e| <= e1; K3 e(k-1) + DZ for |e| < e2.
# DZ = DZr / DZl by the sign of e from rest, swapped (DZl while moving right) above v_th.
# u is in DAC counts about the valve's closed centre (Figs. 7-8 plot command and dead zone in DAC
# units); the valve code is 2252 - u (550 mA = 2252 of 4095 over 0-1 A; a current below centre
# drives +x), converted to coil current by valve.dac. The 50 Hz dither (30 mA) is added by the
# valve driver inside the emulator, so there is no valve.dither block here.
#
# Parameters (the paper prints none but the 50 / 10 mm bands):
# - DZr = 288, DZl = -305 counts: measured dead zone. Constant commands from rest at 0.24 m and
#   0.6 m of stroke do not move the stage at +-240 counts, do at +-252..260 (valve closed zone
#   +-205 counts = 50 mA, plus the 34 N breakaway); tuned a little above it so that the pressure
#   builds to breakaway in ~0.1-0.3 s rather than seconds.
# - K1 = 19040 counts/m (paper's law; 8000 with the extension, see below) with |u| <= 575 counts
#   (the valve ~45 % open): the command limit caps the
#   speed at ~0.6 m/s; a fully open valve reaches 1.3-1.6 m/s, more than the 294 N of the 25 mm
#   piston can stop within the 50 mm brake band (47 kg), and every run overshot by 0.2-0.3 m.
# - e1 = 50 mm (paper). e2 = 2.8 mm instead of the paper's 10 mm: DEVIATION. The emulated stage is
#   a 0.8 Hz air spring (47 kg on 25 mm bore) with little damping (zeta ~0.07 measured open-loop)
#   and the static-to-Coulomb friction drop of 10 N makes each start from rest a hop of several mm
#   unless the velocity brake acts; with e2 = 10 mm phase 3 has no velocity term and the stage
#   limit-cycles around the goal (see the test file). K2 = 4403 counts/m, K_br = 2245 counts/(m/s),
#   K3 = 60140 counts/m, v_th = 1.8 mm/s, e_tol = 0.6 mm: found by a sequential random/local search
#   on this diagram (docs/seeds/rodless_stage.md lists the runs and the sensitivity).
# - velocity: encoder difference over 1 ms, first-order low-pass 14 ms (the seed says nothing).
# EXTENSION (not in the paper; on by default, off with --set casc.value=0): phase 3 as a
# position -> force cascade. The paper's phase 3 (u = K3 e + DZ) has no velocity term; on this
# stage (0.8 Hz air spring, zeta ~0.07, static 34 N -> Coulomb 24 N) every restart from rest then
# hops by several mm, and the result depends on where the last hop lands (docs/seeds/rodless_stage.md,
# "Sensitivity", "Robustness"). With a flow valve, feedback of v only stiffens the loop; damping needs
# the force, i.e. the pressures. In phase 3 (|e| < e2) the command is therefore
#   F_d = K_x e + I - C_v v,  I = K_i int(deadband(e, 0.446 mm)) limited to +-24.8 N,
#   u = sat(K_f g(x) (F_d - A (p_a - p_b))),  u = 0 (valve closed) while at rest (|v| < 1 mm/s)
#   within 0.6 mm of the goal, until |e| > 0.8 mm or |v| > 3 mm/s (else the force loop chatters),
# with p_a, p_b from the SDE1 sensors (2 ms low-pass), A = 4.909 cm^2 (25 mm bore), and g(x) the
# chamber stiffness schedule S(0.8 m)/S(x), S = 1/V_a + 1/V_b, V = 1.757e-5 m^3 + A x (dead volume of
# docs/devices.md §3b): the same valve opening changes the force ~4.6x faster at 30 mm than at 800 mm.
# K_f = 1388 counts/N: a high-gain force loop (0.15 N of force error crosses the valve's +-205-count
# closed zone; the command limit +-574.9 applies). K_x = 9285 N/m, C_v = 2901 N s/m, K_i = 4.12e5 N/(m s),
# e2 = 7.69 mm, K1 = 8000 counts/m (the far band saturates for |e| > 72 mm instead of 30 mm: a slower
# arrival that the brake band stops at mid-stroke too, where the air spring is softest): found by a
# sequential random search (~300 runs) over moves to 30, 100, 600 and 200 mm at 20 degC/46 kg,
# 35 degC/56 kg, 15 degC/56 kg, then checked on the whole robustness set and on a validation set of
# other moves and conditions not used in the search.
# Measured on the Richer-Hurmuzlu model with that tuning (docs/seeds/rodless_stage.md, "Robustness"):
# 72 of 72 moves within 1 mm by 5 s, the paper's moves 3.29 s and 3.07 s.
# Ablation: --set casc.value=0 --set tlead.k=0 --set ctl.K1=19040 --set ctl.e2=2.8mm is the paper's law
# with its previous tuning.
# Metrics on ground truth (true_position), SI units; settling = time from the step until
# |true_position - target| stays below 1 mm. settle_move1/settle_move2 measure against ref.y (the
# step command), so that test cases may change the targets.
plcrt: 1
name: rodless_stage_three_phase_energy
doc: Seed 002 §3.2 three-phase controller + DZl/DZr + phase-3 force cascade, retuned for the energy chamber model (C_v, braking lead, force hold), 0 -> 800 -> 30 mm on the emulated 1200 mm stage (46 kg).
period: 1 ms
duration: 11 s

blocks:
  up:    {type: signal.step, time: 0 s, initial: 0, final: 0.8, doc: "0 -> 800 mm (seed 002 Fig. 7)"}
  down:  {type: signal.step, time: 6 s, initial: 0, final: -0.77, doc: "800 -> 30 mm (seed 002 Fig. 8)"}
  ref:   {type: math.sum, signs: ++, in: [up.y, down.y]}
  xprev: {type: discrete.unit_delay, in: stage.position}
  dx:    {type: math.sum, signs: +-, in: [stage.position, xprev.y]}
  vraw:  {type: math.gain, k: 1000, in: dx.y, doc: "encoder difference / 1 ms"}
  vel:   {type: discrete.filter1, tau: 14.35 ms, in: vraw.y, doc: "velocity estimate"}
  tlead: {type: math.gain, k: 0.02, in: vel.y, doc: "T_b v [m], T_b = 20 ms: braking lead (energy-model retune 2; 0 = off)"}
  xlead: {type: math.sum, signs: ++, in: [stage.position, tlead.y], doc: "x + T_b v: position the stage reaches T_b later"}
  ctl:
    type: control.three_phase
    in: {r: ref.y, x: xlead.y, v: vel.y}
    K1: 8000           # counts/m (paper's law alone: 19040, see header)
    K2: 4403           # counts/m
    K3: 60140          # counts/m
    K_br: 2245         # counts/(m/s)
    e1: 50 mm          # seed 002 §3.2
    e2: 7.69 mm        # seed 002: 10 mm; paper's law alone: 2.8 mm (deviation, see header)
    DZl: -305.3        # counts, measured dead zone (see header)
    DZr: 288
    v_th: 1.8 mm/s
    e_tol: 0.6 mm
    u_min: -574.9
    u_max: 574.9
  # EXTENSION: phase 3 as a position -> force cascade (see header); casc.value = 0 switches it off.
  casc:  {type: math.constant, value: 1, doc: "1: extension on, 0: the paper's phase-3 law"}
  dp:    {type: math.sum, signs: +-, in: [stage.p_a, stage.p_b], doc: "p_a - p_b from the SDE1 sensors [Pa]"}
  dpf:   {type: discrete.filter1, tau: 2 ms, in: dp.y}
  fm:    {type: math.gain, k: 4.909e-4, in: dpf.y, doc: "piston force A (p_a - p_b) [N], 25 mm bore"}
  ec:    {type: math.sum, signs: +-, in: [ref.y, stage.position], doc: "e = r - x"}
  edb:   {type: math.dead_band, start: -0.000446, end: 0.000446, in: ec.y, doc: "dead band +-0.446 mm [m]"}
  fint:  {type: discrete.integrator, gain: 411800, limited: true, lower: -24.8, upper: 24.8, in: edb.y, doc: "I [N]: K_i int(deadband e), +-24.8 N"}
  fkx:   {type: math.gain, k: 9285, in: ec.y, doc: "K_x [N/m]"}
  fcv:   {type: math.gain, k: 2000, in: vel.y, doc: "C_v [N s/m] (2901 on the Richer-Hurmuzlu model; energy-model retune 1)"}
  fd:    {type: math.sum, signs: ++-, in: [fkx.y, fint.y, fcv.y], doc: "force demand F_d [N]"}
  ferr:  {type: math.sum, signs: +-, in: [fd.y, fm.y]}
  gs:    {type: lookup.table1d, in: stage.position, doc: "g(x) = S(0.8 m)/S(x), S = 1/V_a + 1/V_b (chamber stiffness)",
          breakpoints: [0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.75, 0.9, 1.0, 1.1, 1.15, 1.18, 1.2],
          values: [0.121, 0.186, 0.279, 0.423, 0.671, 0.863, 1.048, 1.11, 1.048, 0.863, 0.671, 0.423, 0.279, 0.186, 0.121]}
  fkf0:  {type: math.gain, k: 1388, in: ferr.y, doc: "K_f [counts/N]"}
  fkf:   {type: math.product, ops: '***', in: [fkf0.y, gs.y, hold.y]}
  eabs:  {type: math.abs, in: ec.y}
  efar:  {type: logic.compare_hysteresis, low: 0.0006, high: 0.0008, in: eabs.y, doc: "0 once |e| < 0.6 mm, 1 again above 0.8 mm"}
  vabs:  {type: math.abs, in: vel.y}
  vmov:  {type: logic.compare_hysteresis, low: 0.001, high: 0.003, in: vabs.y, doc: "1 while moving (|v| > 3 mm/s, until < 1 mm/s)"}
  hold:  {type: math.max, in: [efar.y, vmov.y], doc: "0 = hold: at rest within 0.6 mm, valve closed (the stage is held by stiction)"}
  inph3: {type: logic.compare_hysteresis, low: 2.5, high: 2.6, in: ctl.phase, doc: "1 in phase 3"}
  cason: {type: math.product, ops: '**', in: [inph3.y, casc.y]}
  # Energy-model retune 3: force hold at rest against the closed-centre leak (fhk.k = 0 switches it off).
  one:   {type: math.constant, value: 1}
  nhold: {type: math.sum, signs: +-, in: [one.y, hold.y], doc: "1 while holding"}
  fmabs: {type: math.abs, in: fm.y}
  fgate: {type: logic.compare_hysteresis, low: 5, high: 30, in: fmabs.y, doc: "1 from |F| > 30 N until |F| < 5 N (breakaway 34 N)"}
  fhk:   {type: math.gain, k: -1000, in: fm.y, doc: "-K_h [counts/N], pushes the piston force back towards 0"}
  fhp:   {type: math.product, ops: '****', in: [fhk.y, gs.y, nhold.y, fgate.y]}
  fhs:   {type: math.saturation, lower: -400, upper: 400, in: fhp.y, doc: "+-400 counts: just past the +-205-count closed zone, a gentle pulse"}
  fcmd:  {type: math.sum, signs: ++, in: [fkf.y, fhs.y]}
  ucas:  {type: logic.switch, threshold: 0.5, in: {on_true: fcmd.y, control: cason.y, on_false: ctl.u}}
  usat:  {type: math.saturation, lower: -574.9, upper: 574.9, in: ucas.y, doc: "same limits as ctl"}
  centre: {type: math.constant, value: 2252, doc: "550 mA closed centre in 12-bit codes over 0-1 A"}
  code:  {type: math.sum, signs: +-, in: [centre.y, usat.y], doc: "current below centre drives +x"}
  dac:   {type: valve.dac, bits: 12, v_min: 0, v_max: 1, direction: code_to_volts, in: code.y, doc: "code -> coil current [A]"}

io:
  stage:
    type: emulator.cylinder
    preset: origa_p210_1200      # 46 kg payload + 1 kg carriage (assumed), 3.5 kgf static friction
    valve: current5
    initial_position: 0          # the paper's 0 mm: chamber-A end
    encoder_resolution: 20 um    # seed 002: rotary encoder, 20 um accuracy
    in: {valve_cmd: dac.v_q}

metrics:
  settle_1mm_up: {settling_time: stage.true_position, from: 0, to: 6, target: 0.8, band: 0.001}
  settle_1mm_down: {settling_time: stage.true_position, from: 6, to: 10, target: 0.03, band: 0.001}
  overshoot_up: {max: stage.true_position, minus: ref.y, from: 0, to: 5.99}
  undershoot_down: {min: stage.true_position, minus: ref.y, from: 6, to: 10}
  final_error: {final: stage.true_position, minus: ref.y}
  settle_move1: {settling_time: stage.true_position, minus: ref.y, from: 0, to: 5.999, target: 0, band: 0.001}
  settle_move2: {settling_time: stage.true_position, minus: ref.y, from: 6, to: 11, target: 0, band: 0.001}
  x_min: {min: stage.true_position, from: 0.5}
  x_max: {max: stage.true_position}
