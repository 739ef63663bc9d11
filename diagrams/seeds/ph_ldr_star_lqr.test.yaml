# Diagram tests of the force-state LQR on the corrected PH-LDR emulator (ph_ldr_star_lqr.yaml).
# The paper's fuzzy-PID + NNPC leaves the workspace within a second on this plant (every noise
# seed); this controller holds. It does not reach the paper's 6.5 mm: measured e3D 12.3 mm
# (seed 1; 13.9 mm median over noise seeds 1-6), so the bands are regression bounds with a 10 %
# margin, not the paper's figures (docs/seeds/ph_ldr.md, "On the corrected emulator").
diagram: ph_ldr_star_lqr.yaml
cases:
  - name: the star on the corrected emulator, stable and within the measured bounds
    expect:
      - {metric: e3d_max, max: 0.0135}
      - {metric: e1_max, max: 0.0118}
      - {metric: e2_max, max: 0.0182}
      - {metric: e3_max, max: 0.0159}
      - {always: "cmd.y[0]", min: 0, max: 10}
      - {always: "cmd.y[1]", min: 0, max: 10}
      - {always: "cmd.y[2]", min: 0, max: 10}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: another sensor noise seed (measured e3D 14.6 mm, the worst of seeds 1-6)
    set: {robot.seed: 6}
    expect:
      - {metric: e3d_max, max: 0.0161}
  - name: "envelope sample (6.2 bar, 28.6 degC, 0.34 kg, friction x1.13, mass x1.09, valve x1.04): e3D 20.2 mm measured"
    set: {robot.supply_pressure_gauge: 6.1941 bar, robot.temperature: 301.73 K, robot.payload: 0.34408 kg,
          robot.static_friction: 56.625 N, robot.coulomb_friction: 39.6375 N, robot.viscous_friction: 13.137,
          robot.carriage_mass: 0.98271 kg, robot.platform_mass: 0.54595 kg, robot.arm_mass: 0.163785 kg,
          robot.valve_conductance: 2.8622e-8}
    expect:
      - {metric: e3d_max, max: 0.0222}
      - {always: "robot.health[0]", min: 0, max: 0}
