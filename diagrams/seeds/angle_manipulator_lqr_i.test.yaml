# Diagram tests of the LQR with integral action on the corrected angle manipulator emulator
# (angle_manipulator_lqr_i.yaml). Paper (seed 002 §2.2): the 180 deg move "inside 2 s". Measured:
# 0.813 s, final error 0.52 mrad, overshoot 0.045 rad; over the uncertainty envelope (243
# samples, tools/sweep_envelope.sh) at most 1.12 s and 5.6 mrad. On the same plant the paper's
# LQR (angle_manipulator_lqr.yaml) settles within 2 % in 1.75 s, but its valves limit-cycle and
# the arm creeps past the target (0.017 rad at 4 s).
diagram: angle_manipulator_lqr_i.yaml
cases:
  - name: the 180 deg move settles within 2 percent inside the paper's 2 s on the corrected plant
    expect:
      - {metric: settle_2pct, max: 2.0}          # the paper's bound
      - {metric: settle_2pct, max: 0.9}          # measured 0.813 s: regression margin
      - {metric: final_error, max: 1.0e-3}
      - {metric: overshoot, max: 0.05}
      - {always: "plant.health[1]", min: 0, max: 0}   # valve_cmd never out of range (the SDE1s may read below 0 bar: health[3])
  - name: "envelope's slowest corner (5 bar, 35 degC, mass x1.2, valve x1.15): inside 2 s (measured 1.12 s)"
    set: {plant.supply_pressure_gauge: 5 bar, plant.temperature: 35 degC, plant.mass: 6 kg, plant.valve_conductance: 3.1625e-8}
    expect:
      - {metric: settle_2pct, max: 2.0}
      - {metric: settle_2pct, max: 1.25}
  - name: "envelope's largest final error (5 bar, 20 degC, friction x1.3, mass x1.1, valve x0.85): 5.6 mrad measured"
    set: {plant.supply_pressure_gauge: 5 bar, plant.temperature: 20 degC, plant.viscous: 0.65, plant.static_friction: 65 N,
          plant.coulomb_friction: 52 N, plant.mass: 5.5 kg, plant.valve_conductance: 2.3375e-8}
    expect:
      - {metric: settle_2pct, max: 2.0}
      - {metric: final_error, max: 0.0062}
  - name: without the integral state the friction holds the arm at the edge of the band
    set: {lqr.q: [[30, 0, 0, 0], [0, 300, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0e-9]]}
    expect:
      - {metric: final_error, min: 0.03}
