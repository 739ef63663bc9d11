# Diagram tests of the seed 002 §3.2 three-phase controller on the 1200 mm stage
# (0 -> 800 mm at 0 s, 800 -> 30 mm at 6 s). Run:
#   plcrt test diagrams/seeds/rodless_stage_three_phase.test.yaml
# Paper (seed 002 §3.2, Figs. 7-8): |error| < 1 mm after 4 s and after 3.3 s.
# Caution: the landing of the last stick-slip hop decides the settling time; the nominal diagram
# meets both bands, but the down move's time depends on the state the stage rests in when the
# step comes (docs/seeds/rodless_stage.md, "Sensitivity"). A change to the emulator's friction,
# valve or chamber model may therefore move these numbers by seconds: re-tune, do not widen.
diagram: rodless_stage_three_phase.yaml
cases:
  - name: both moves settle within 1 mm no later than the paper (4 s up, 3.3 s down)
    expect:
      - {metric: settle_1mm_up, min: 0, max: 4.0}
      - {metric: settle_1mm_down, min: 0, max: 3.3}
      - {always: stage.true_position, min: 0.799, max: 0.801, from: 4.0 s, to: 5.99 s}
      - {settles: stage.true_position, target: 0.03, band: 0.001, by: 9.3 s}
      - {metric: final_error, min: -0.001, max: 0.001}
  - name: no end cap is hit, the overshoot is small, the valve current stays within 0-1 A
    expect:
      - {always: stage.true_position, min: 0.005, max: 1.19, from: 1 s}
      - {metric: overshoot_up, max: 0.03}
      - {metric: undershoot_down, min: -0.015}
      - {always: stage.true_valve_cmd, min: 0.0, max: 1.0}
      - {always: dac.clipped, max: 0}
      - {always: ctl.u, min: -574.9, max: 574.9}
  - name: without the dead-zone signals (DZl = DZr = 0) the stage stalls outside the 1 mm band
    # Measured: 2.5-7.9 mm beyond 800 mm over 5-6 s, 5.8-17 mm beyond 30 mm over 9-10 s.
    set: {ctl.DZl: 0, ctl.DZr: 0}
    expect:
      - {always: stage.true_position, min: 0.802, from: 5 s, to: 5.99 s}
      - {always: stage.true_position, min: 0.034, from: 9 s}
  - name: with the paper's e2 = 10 mm (no velocity brake below 10 mm) the down move does not settle
    # Measured: settle_1mm_up 5.99 s; on the way down a limit cycle of hops between 6.6 and 38 mm
    # over 9-10 s (undershoot -23 mm), never inside the 1 mm band.
    set: {ctl.e2: 0.01}
    expect:
      - {metric: undershoot_down, max: -0.015}
      - {metric: settle_1mm_up, min: 4.5}
  - name: with the valve fully open in phase 1 the stage overshoots by 0.36 m into the far half
    set: {ctl.u_max: 2252, ctl.u_min: -1843}
    expect:
      - {metric: overshoot_up, min: 0.2}
