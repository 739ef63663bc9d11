# Diagram tests of the force-state LQR with valve dither on the corrected PH-LDR emulator
# (ph_ldr_star_lqr.yaml). The paper's fuzzy-PID + NNPC leaves the workspace within a second on
# this plant (every noise seed); this controller meets the paper's figures at the nominal plant
# (measured e3D 3.15 mm, e1 / e2 / e3 3.51 / 3.38 / 4.02 mm against the paper's 6.5 / 6.0 / 5.8 /
# 6.0 mm), so those are the bands. Over the envelope 652 of its 729 grid corners meet 6.5 mm; the
# slow corner (5 bar, friction x 1.3, the valve's flow x 0.85) does not, and is pinned below as a
# regression bound with a 10 % margin (docs/seeds/ph_ldr.md, "On the corrected emulator").
diagram: ph_ldr_star_lqr.yaml
cases:
  - name: the star on the corrected emulator meets the paper's figures
    expect:
      - {metric: e3d_max, max: 0.0065}
      - {metric: e1_max, max: 0.0060}
      - {metric: e2_max, max: 0.0058}
      - {metric: e3_max, max: 0.0060}
      - {always: "cmd.y[0]", min: 0, max: 10}
      - {always: "cmd.y[1]", min: 0, max: 10}
      - {always: "cmd.y[2]", min: 0, max: 10}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: another sensor noise seed meets them too (measured e3D 3.21 mm)
    set: {robot.seed: 6}
    expect:
      - {metric: e3d_max, max: 0.0065}
      - {metric: e1_max, max: 0.0060}
      - {metric: e2_max, max: 0.0058}
      - {metric: e3_max, max: 0.0060}
  - name: "the envelope's slow corner (5 bar, 20 degC, friction x1.3, valve x0.85): e3D 10.4 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 20 degC, robot.static_friction: 65 N,
          robot.coulomb_friction: 45.5 N, robot.viscous_friction: 15.08, robot.valve_conductance: 2.3375e-8}
    expect:
      - {metric: e3d_max, max: 0.0115}
      - {always: "robot.health[0]", min: 0, max: 0}
