# Diagram tests of the PH-LDR helix (seed 000 §5.2). Bands: the paper's measured figures
# (e_3D <= 6.1 mm, axes within 6 / 7 / 7 mm), on the emulator's ground truth.
# Measured (24 degC): e3D 5.58, axes 4.79 / 4.27 / 4.65 mm; 28 degC: 5.99, 4.69 / 3.90 / 4.32 mm.
diagram: ph_ldr_helix.yaml
cases:
  - name: fuzzy-PID + NNPC at 24 degC within the paper's figures
    expect:
      - {metric: e3d_max, max: 0.0061}
      - {metric: e1_max, max: 0.006}
      - {metric: e2_max, max: 0.007}
      - {metric: e3_max, max: 0.007}
      - {always: "cmd.y[0]", min: 0, max: 10}
      - {always: "cmd.y[1]", min: 0, max: 10}
      - {always: "cmd.y[2]", min: 0, max: 10}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: the same controller at 28 degC (the NNPC's temperature input) still within them
    set: {robot.temperature: 28 degC}
    expect:
      - {metric: e3d_max, max: 0.0061}
      - {metric: e1_max, max: 0.006}
      - {metric: e2_max, max: 0.007}
      - {metric: e3_max, max: 0.007}
  - name: the helix climbs from -65 to -60 cm
    expect:
      - {at: 3 s, signal: "ref.p[2]", value: -0.65, tol: 1e-9}
      - {at: 3 s, signal: "ref.p[1]", value: 0.10, tol: 1e-9}
      - {at: 33.9 s, signal: "robot.true_p[2]", value: -0.60, tol: 0.006}
  - name: without pre-compensation the errors exceed the paper's bound
    set: {precomp.value: 0}
    expect:
      - {metric: e3d_max, min: 0.0075}
  # The uncertainty envelope's worst corner as measured (docs/seeds/ph_ldr.md), with a 10 %
  # regression margin; the paper's 6.1 mm is not met there.
  - name: "envelope corner (5 bar, 35 degC, 0.5 kg, friction x0.7, mass x1.2, valve x1.15): e3D 12.5 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 35 degC, robot.payload: 0.5 kg, robot.static_friction: 21 N,
          robot.coulomb_friction: 17.5 N, robot.viscous_friction: 35, robot.carriage_mass: 1.08 kg, robot.platform_mass: 0.6 kg,
          robot.arm_mass: 0.18 kg, robot.valve_conductance: 7.13e-9}
    expect:
      - {metric: e3d_max, max: 0.0138}
      - {always: "robot.health[0]", min: 0, max: 0}
