# Diagram tests of the seed 002 §3.3 fuzzy controller on the 1200 mm stage (100 -> 560 mm).
# Run: plcrt test diagrams/seeds/rodless_stage_fuzzy.test.yaml
# Bands: the paper prints no number for this move; the FLC is "quicker" than the three-phase
# controller (< 1 mm in 4 s over 800 mm), with "some oscillations" (our bound: 10 mm).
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
  - name: without the dead-zone signal the loop does not settle (limit cycle around the goal)
    # Measured: overshoot 139 mm, then a +-100 mm limit cycle (down to 450 mm at 4 s): the valve's
    # closed zone and the 34 N breakaway act as a dead zone the rules alone do not cross gently.
    set: {dzc.DZl: 0, dzc.DZr: 0}
    expect:
      - {metric: overshoot, min: 0.05}
      - {eventually: stage.true_position, max: 0.50, by: 5 s}
  - name: with the paper's whole-stroke normalisation (K = 1/1.2 m) the stage stops short
    # Seed 002 §3.3: K = 2.1406e-5 per encoder pulse = 1/1.2 m; measured: stalls 45 mm short.
    set: {ke.k: 0.8333, kde.k: -0.8333}
    expect:
      - {always: stage.true_position, max: 0.55, from: 4.5 s}
