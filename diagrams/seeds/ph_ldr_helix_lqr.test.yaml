# Diagram tests of the force-state LQR with valve dither on the corrected PH-LDR emulator, helix
# (ph_ldr_helix_lqr.yaml, the star's controller). It meets the paper's figures at the nominal plant
# (measured e3D 4.24 mm, e1 / e2 / e3 5.93 / 6.47 / 5.97 mm against the paper's 6.1 / 6 / 7 / 7 mm),
# so those are the bands. Over the envelope 616 of its 729 grid corners meet 6.1 mm; the slow
# corner below does not and is a regression bound with a 10 % margin (docs/seeds/ph_ldr.md).
diagram: ph_ldr_helix_lqr.yaml
cases:
  - name: the helix on the corrected emulator meets the paper's figures
    expect:
      - {metric: e3d_max, max: 0.0061}
      - {metric: e1_max, max: 0.0060}
      - {metric: e2_max, max: 0.0070}
      - {metric: e3_max, max: 0.0070}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: another sensor noise seed meets them too
    set: {robot.seed: 6}
    expect:
      - {metric: e3d_max, max: 0.0061}
      - {metric: e1_max, max: 0.0060}
  - name: "the envelope's slow corner (5 bar, 20 degC, 0.5 kg, friction x1.3, mass x1.1, valve x0.85): e3D 15.7 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 20 degC, robot.payload: 0.5 kg,
          robot.static_friction: 65 N, robot.coulomb_friction: 45.5 N, robot.viscous_friction: 15.08,
          robot.carriage_mass: 0.99 kg, robot.platform_mass: 0.55 kg, robot.arm_mass: 0.165 kg,
          robot.valve_conductance: 2.3375e-8}
    expect:
      - {metric: e3d_max, max: 0.0173}
      - {always: "robot.health[0]", min: 0, max: 0}
