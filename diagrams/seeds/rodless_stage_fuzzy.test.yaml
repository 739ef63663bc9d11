# Diagram tests of the seed 002 §3.3 fuzzy controller on the 1200 mm stage (100 -> 560 mm).
# Run: plcrt test diagrams/seeds/rodless_stage_fuzzy.test.yaml
# Bands: the paper prints no number for this move; the FLC is "quicker" than the three-phase
# controller (< 1 mm in 4 s over 800 mm), with "some oscillations" (our bound: 10 mm).
# The diagram runs the FLC plus the force cascade near the goal (extension, on by default); cases
# marked "FLC alone" switch it off (casc.value 0), which is the diagram before the extension.
# On the emulator's default chambers (the energy model) the FLC alone and the 35 degC move miss
# the paper's 4 s; the cases say so and keep the measured figures as regression bounds.
diagram: rodless_stage_fuzzy.yaml
cases:
  - name: settles within 1 mm in under 4 s with less than 10 mm overshoot
    expect:
      - {metric: settle_1mm, min: 0, max: 4.0}
      - {metric: overshoot, max: 0.010}
      - {settles: stage.true_position, target: 0.56, band: 0.001, by: 4.5 s}
      - {metric: final_error, min: -0.001, max: 0.001}
  - name: nothing moves before the step, no end stop is hit, the valve current stays in 0-1 A
    expect:
      - {always: stage.true_position, min: 0.0995, max: 0.1005, to: 0.49 s}
      - {always: stage.true_position, min: 0.02, max: 1.18}
      - {always: stage.true_valve_cmd, min: 0.0, max: 1.0}
      - {always: dac.clipped, max: 0}
  - name: "FLC alone: without the dead-zone signal the loop does not settle (limit cycle around the goal)"
    # Measured: overshoot 139 mm, then a +-100 mm limit cycle (down to 450 mm at 4 s): the valve's
    # closed zone and the 34 N breakaway act as a dead zone the rules alone do not cross gently.
    set: {casc.value: 0, dzc.DZl: 0, dzc.DZr: 0}
    expect:
      - {metric: overshoot, min: 0.05}
      - {eventually: stage.true_position, max: 0.50, by: 5 s}
  - name: "FLC alone: with the paper's whole-stroke normalisation (K = 1/1.2 m) the stage stops short"
    # Seed 002 §3.3: K = 2.1406e-5 per encoder pulse = 1/1.2 m; measured: stalls 45 mm short.
    set: {casc.value: 0, ke.k: 0.8333, kde.k: -0.8333}
    expect:
      - {always: stage.true_position, max: 0.55, from: 4.5 s, to: 5 s}
  - name: "FLC alone (extension off): the paper's move misses 4 s, overshoot below 10 mm"
    # Measured on the energy chambers: 4.47 s, 2.0 mm, and it leaves the band again (on the
    # fixed-exponent chambers the diagram was first tuned on: 3.110 s, 2.74 mm).
    set: {casc.value: 0}
    expect:
      - {metric: settle_1mm, min: 4.0, max: 5.0}
      - {metric: overshoot, max: 0.010}
  # Robustness set (docs/seeds/rodless_stage.md, "Robustness"); the whole set (54 moves) is measured by
  # the loop documented there. Bound: within 1 mm by 5 s after the step.
  - name: "robustness: the paper's move at 35 degC within 5 s, overshoot below 20 mm (FLC alone: not within 6 s)"
    # Measured 4.73 s, 18.2 mm: the paper's 4 s is missed here (on the fixed-exponent chambers:
    # within 4 s, below 10 mm).
    set: {stage.temperature: 35 degC}
    expect:
      - {metric: settle_move, min: 0, max: 5.0}
      - {metric: overshoot, max: 0.020}
  - name: "robustness, FLC alone: the paper's move at 35 degC does not settle within 6 s"
    set: {casc.value: 0, stage.temperature: 35 degC}
    expect:
      - {metric: settle_move, min: 5.9}
  - name: "robustness: 800 -> 30 mm at 35 degC + 10 kg within 5 s, no end-cap contact"
    set: {stage.initial_position: 0.6666666666667, xprev.initial: 0.8, ref.initial: 0.8, ref.final: 0.03, stage.temperature: 35 degC, stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_move, min: 0, max: 5.0}
      - {metric: x_min, min: 0.02}
      - {always: stage.true_valve_cmd, min: 0.0, max: 1.0}
      # (dac.clipped is 1 in the first second: the FLC's full-left command + DZr asks for more than 1 A,
      # the 12-bit code saturates at 4095 = fully open towards B, which the valve accepts.)
  - name: "robustness: 0 -> 900 mm at 15 degC within 5 s"
    set: {stage.initial_position: 0, xprev.initial: 0, ref.initial: 0, ref.final: 0.9, stage.temperature: 15 degC}
    expect:
      - {metric: settle_move, min: 0, max: 5.0}
      - {metric: x_max, max: 0.905}
  - name: "robustness: short move 560 -> 580 mm at 20 degC + 10 kg within 2 s"
    set: {stage.initial_position: 0.4666666666667, xprev.initial: 0.56, ref.initial: 0.56, ref.final: 0.58, stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_move, min: 0, max: 2.0}
  - name: "robustness: the 50 mm move 580 -> 530 mm at 35 degC + 10 kg within 4 s"
    # Measured 3.06 s (on the fixed-exponent chambers it did not settle by 6.5 s).
    set: {stage.initial_position: 0.4833333333333, xprev.initial: 0.58, ref.initial: 0.58, ref.final: 0.53, stage.temperature: 35 degC, stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_move, min: 0, max: 4.0}
  # The uncertainty envelope (docs/seeds/rodless_stage.md): friction x0.7, 5 bar and the smaller
  # valve (on the fixed-exponent chambers the fuzzy law stopped 39.5 mm short there).
  - name: "envelope corner (friction x0.7, 5 bar, valve x0.85): settles, later than the paper's 4 s"
    set: {stage.friction_scale: 0.7, stage.supply_pressure_gauge: 5 bar, stage.valve_conductance: 5.27e-9}
    expect:
      - {metric: settle_move, min: 4.0, max: 5.0}   # measured 4.52 s
      - {metric: final_error, min: -0.001, max: 0.001}
