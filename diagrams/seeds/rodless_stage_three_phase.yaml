# Seed 002 §3.2: the three-phase position controller with dead-zone signals DZl/DZr on the 1200 mm
# rod-less stage of §3.1 (Origa P210, 25 mm bore, 46 kg payload, 3.5 kgf static friction, current
# valve 0-300-500-600-800 mA with 50 Hz dither, 12-bit DAC, 6 bar, 20 um encoder).
# Moves: 0 -> 800 mm at t = 0 (seed 002 Fig. 7), 800 -> 30 mm at t = 6 s (Fig. 8).
# Paper: error below 1 mm after 4 s (0 -> 800 mm) and after 3.3 s (800 -> 30 mm).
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
# - K1 = 19040 counts/m with |u| <= 575 counts (the valve ~45 % open): the command limit caps the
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
# Metrics on ground truth (true_position), SI units; settling = time from the step until
# |true_position - target| stays below 1 mm.
plcrt: 1
name: rodless_stage_three_phase
doc: Seed 002 §3.2 three-phase controller + DZl/DZr, 0 -> 800 -> 30 mm on the emulated 1200 mm stage (46 kg).
period: 1 ms
duration: 10 s

blocks:
  up:    {type: signal.step, time: 0 s, initial: 0, final: 0.8, doc: "0 -> 800 mm (seed 002 Fig. 7)"}
  down:  {type: signal.step, time: 6 s, initial: 0, final: -0.77, doc: "800 -> 30 mm (seed 002 Fig. 8)"}
  ref:   {type: math.sum, signs: ++, in: [up.y, down.y]}
  xprev: {type: discrete.unit_delay, in: stage.position}
  dx:    {type: math.sum, signs: +-, in: [stage.position, xprev.y]}
  vraw:  {type: math.gain, k: 1000, in: dx.y, doc: "encoder difference / 1 ms"}
  vel:   {type: discrete.filter1, tau: 14.35 ms, in: vraw.y, doc: "velocity estimate"}
  ctl:
    type: control.three_phase
    in: {r: ref.y, x: stage.position, v: vel.y}
    K1: 19040          # counts/m
    K2: 4403           # counts/m
    K3: 60140          # counts/m
    K_br: 2245         # counts/(m/s)
    e1: 50 mm          # seed 002 §3.2
    e2: 2.8 mm         # seed 002: 10 mm (deviation, see header)
    DZl: -305.3        # counts, measured dead zone (see header)
    DZr: 288
    v_th: 1.8 mm/s
    e_tol: 0.6 mm
    u_min: -574.9
    u_max: 574.9
  centre: {type: math.constant, value: 2252, doc: "550 mA closed centre in 12-bit codes over 0-1 A"}
  code:  {type: math.sum, signs: +-, in: [centre.y, ctl.u], doc: "current below centre drives +x"}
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
