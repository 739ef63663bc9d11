# Diagram tests of the seed 002 §3.2 three-phase controller on the 1200 mm stage
# (0 -> 800 mm at 0 s, 800 -> 30 mm at 6 s). Run:
#   plcrt test diagrams/seeds/rodless_stage_three_phase.test.yaml
# Paper (seed 002 §3.2, Figs. 7-8): |error| < 1 mm after 4 s and after 3.3 s.
# The diagram runs the paper's law plus the phase-3 force cascade (extension, on by default); the
# cases marked "paper's law" switch it off with the previous tuning (casc.value 0, K1 19040, e2 2.8 mm),
# which is the diagram before the extension bit for bit. With the paper's law alone the landing of
# the last stick-slip hop decides the settling time (docs/seeds/rodless_stage.md, "Sensitivity").
# The emulator's default chambers are the energy model (gas temperature as a state): stiffer on
# the final approach than the fixed exponents this diagram was tuned on, so the way down ends in a
# relay limit cycle about 30 mm and several cases below fall short of the paper; the extension for
# them is rodless_stage_three_phase_energy.yaml, which meets both moves (its own test file).
diagram: rodless_stage_three_phase.yaml
cases:
  - name: the way up settles within 1 mm inside the paper's 4 s; the way down does not settle in its 3.3 s
    expect:
      - {metric: settle_1mm_up, min: 0, max: 4.0}          # measured 3.54 s
      - {always: stage.true_position, min: 0.799, max: 0.801, from: 4.0 s, to: 5.99 s}
      # a relay limit cycle of the force loop about 30 mm (measured 28.2 .. 31.7 mm after 9.5 s):
      # the "settling" at 3.97 s is a pass through the band, not a rest
      - {metric: settle_1mm_down, min: 3.3}
      - {always: stage.true_position, min: 0.027, max: 0.033, from: 9.5 s}
      - {metric: x_min, max: 0.0287}   # measured 28.1 mm: it keeps moving
  - name: no end cap is hit, the overshoot is small, the valve current stays within 0-1 A
    expect:
      - {always: stage.true_position, min: 0.005, max: 1.19, from: 1 s}
      - {metric: overshoot_up, max: 0.015}     # measured 10.7 mm (paper's law: 32.2 mm)
      - {metric: undershoot_down, min: -0.003}  # measured -1.9 mm (paper's law: -10.1 mm)
      - {always: stage.true_valve_cmd, min: 0.0, max: 1.0}
      - {always: dac.clipped, max: 0}
      - {always: ctl.u, min: -574.9, max: 574.9}
  - name: "paper's law: without the dead-zone signals (DZl = DZr = 0) the way down stalls outside the 1 mm band"
    # Measured: up settles at 5.49 s; 4.8-24.8 mm beyond 30 mm over 9-11 s.
    set: {casc.value: 0, ctl.K1: 19040, ctl.e2: 2.8 mm, ctl.DZl: 0, ctl.DZr: 0}
    expect:
      - {metric: settle_1mm_up, min: 5.0}
      - {always: stage.true_position, min: 0.034, from: 9 s}
  - name: "paper's law: with the paper's e2 = 10 mm (no velocity brake below 10 mm) the down move does not settle"
    # Measured: settle_1mm_up 5.99 s; on the way down a limit cycle of hops between 6.6 and 38 mm
    # over 9-10 s (undershoot -23 mm), never inside the 1 mm band.
    set: {casc.value: 0, ctl.K1: 19040, ctl.e2: 0.01}
    expect:
      - {metric: undershoot_down, max: -0.015}
      - {metric: settle_1mm_up, min: 4.5}
  - name: "paper's law: with the valve fully open in phase 1 the stage overshoots by 0.36 m into the far half"
    set: {casc.value: 0, ctl.K1: 19040, ctl.e2: 2.8 mm, ctl.u_max: 2252, ctl.u_min: -1843, usat.upper: 2252, usat.lower: -1843}
    expect:
      - {metric: overshoot_up, min: 0.2}
  - name: "paper's law (extension off, previous tuning): neither move settles within 1 mm"
    # Measured: stick-slip hops end 5.1 mm from 30 mm, overshoot 32.2 mm (on the fixed-exponent
    # chambers this was 3.664 s and 3.165 s).
    set: {casc.value: 0, ctl.K1: 19040, ctl.e2: 2.8 mm}
    expect:
      - {metric: settle_move1, min: 5.9}
      - {metric: settle_move2, min: 4.9}
      - {metric: overshoot_up, min: 0.015}
  # Robustness set (docs/seeds/rodless_stage.md, "Robustness"): one case per kind of move and
  # condition; the whole set (72 moves) is measured by the loop documented there.
  - name: "robustness: 300 -> 1000 -> 100 mm at 35 degC + 10 kg, both moves within 5 s (paper's law: neither)"
    set: {stage.initial_position: 0.25, xprev.initial: 0.3, up.final: 1.0, down.final: -0.9, stage.temperature: 35 degC, stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_move1, min: 0, max: 5.0}
      - {metric: settle_move2, min: 0, max: 5.0}
      - {metric: x_min, min: 0.05}
      - {metric: x_max, max: 1.01}
      - {always: stage.true_valve_cmd, min: 0.0, max: 1.0}
      - {always: usat.y, min: -574.9, max: 574.9}
  - name: "robustness, paper's law: 300 -> 1000 -> 100 mm at 35 degC + 10 kg settles the way up only"
    set: {casc.value: 0, ctl.K1: 19040, ctl.e2: 2.8 mm, stage.initial_position: 0.25, xprev.initial: 0.3, up.final: 1.0, down.final: -0.9, stage.temperature: 35 degC, stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_move1, max: 4.5}    # measured 3.89 s
      - {metric: settle_move2, min: 4.9}
  - name: "robustness: 100 -> 560 -> 200 mm at 15 degC, both moves within 5 s"
    set: {stage.initial_position: 0.0833333333333, xprev.initial: 0.1, up.final: 0.56, down.final: -0.36, stage.temperature: 15 degC}
    expect:
      - {metric: settle_move1, min: 0, max: 5.0}
      - {metric: settle_move2, min: 0, max: 5.0}
  - name: "robustness: 0 -> 900 -> 600 mm at 35 degC + 10 kg (softest air spring): up within 5 s, the way down does not settle"
    # Measured: 4.12 s up; down a 77 mm undershoot and a 2.8 mm miss at 11 s.
    set: {up.final: 0.9, down.final: -0.3, stage.temperature: 35 degC, stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_move1, min: 0, max: 5.0}
      - {metric: settle_move2, min: 4.9}
      - {always: stage.true_position, min: 0.5, max: 0.62, from: 10.5 s}   # measured up to 612 mm
  - name: "robustness: short moves 560 -> 580 -> 530 mm at 35 degC, within 2.5 s each"
    set: {stage.initial_position: 0.4666666666667, xprev.initial: 0.56, up.final: 0.58, down.final: -0.05, stage.temperature: 35 degC}
    expect:
      - {metric: settle_move1, min: 0, max: 2.5}
      - {metric: settle_move2, min: 0, max: 2.5}
  - name: "robustness: 0 -> 800 -> 30 mm at 20 degC + 10 kg: within 4 s and 3.3 s, no end-cap contact"
    set: {stage.payload_extra: 10 kg}
    expect:
      - {metric: settle_1mm_up, min: 0, max: 4.0}
      - {metric: settle_1mm_down, min: 0, max: 3.3}
      - {metric: x_min, min: 0.02}
  - name: "the valve is closed while the stage rests at the goal (no chatter of the force loop)"
    expect:
      - {always: usat.y, min: -1, max: 1, from: 5.0 s, to: 5.99 s}
      - {always: hold.y, max: 0, from: 5.0 s, to: 5.99 s}
  # The uncertainty envelope (docs/seeds/rodless_stage.md): a corner where the 0 -> 800 mm move
  # does not settle to 1 mm within its 6 s (measured), but ends within 2 mm and the way down
  # still settles; the regression bound keeps it from getting worse.
  - name: "envelope corner (friction x1.3, +4.7 kg, 5 bar, valve x0.85): the move ends within 2 mm, settles down"
    set: {stage.friction_scale: 1.3, stage.payload_extra: 4.7 kg, stage.supply_pressure_gauge: 5 bar, stage.valve_conductance: 5.27e-9}
    expect:
      - {metric: final_error, min: -0.002, max: 0.002}
      - {metric: settle_move2, max: 4.8}
