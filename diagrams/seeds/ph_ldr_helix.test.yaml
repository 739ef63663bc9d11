# Diagram tests of the PH-LDR helix (seed 000 §5.2), the paper's fuzzy-PID + NNPC, on the
# emulator's defaults (as ph_ldr_star.test.yaml). The paper measured e_3D <= 6.1 mm, axes within
# 6 / 7 / 7 mm; the paper's structure retuned on this plant does not reach them (a stick-slip
# limit cycle, docs/seeds/ph_ldr.md). Bounds: the measured figures with a small regression
# margin; ph_ldr_helix_lqr.test.yaml asserts the paper's figures for the controller beyond it.
# Measured (24 degC): e3D 14.43, axes 11.32 / 11.01 / 10.86 mm; 28 degC: 12.80, 10.73 / 10.59 / 10.22 mm.
diagram: ph_ldr_helix.yaml
cases:
  - name: fuzzy-PID + NNPC at 24 degC, short of the paper's 6.1 mm by its stick-slip
    expect:
      - {metric: e3d_max, max: 0.0155}
      - {metric: e1_max, max: 0.0125}
      - {metric: e2_max, max: 0.0122}
      - {metric: e3_max, max: 0.0120}
      - {always: "cmd.y[0]", min: 0, max: 10}
      - {always: "cmd.y[1]", min: 0, max: 10}
      - {always: "cmd.y[2]", min: 0, max: 10}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: the same controller at 28 degC (the NNPC's temperature input)
    set: {robot.temperature: 28 degC}
    expect:
      - {metric: e3d_max, max: 0.0141}
      - {metric: e1_max, max: 0.0118}
      - {metric: e2_max, max: 0.0117}
      - {metric: e3_max, max: 0.0113}
  - name: the helix climbs from -65 to -60 cm
    expect:
      - {at: 3 s, signal: "ref.p[2]", value: -0.65, tol: 1e-9}
      - {at: 3 s, signal: "ref.p[1]", value: 0.10, tol: 1e-9}
      - {at: 33.9 s, signal: "robot.true_p[2]", value: -0.60, tol: 0.006}
  - name: without pre-compensation the errors are more than twice as large
    set: {precomp.value: 0}
    expect:
      - {metric: e3d_max, min: 0.030}     # measured 37.0 mm
  # The uncertainty envelope's worst corner (docs/seeds/ph_ldr.md), with a 10 % regression
  # margin. Every corner runs to the end (without the NNPC's temperature hold, 66 at 35 degC
  # went unstable), none within the paper's 6.1 mm.
  - name: "envelope corner (5 bar, 27.5 degC, friction x1.3, mass x1.2, valve x0.85): e3D 24.6 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 27.5 degC, robot.static_friction: 65 N,
          robot.coulomb_friction: 45.5 N, robot.viscous_friction: 15.08, robot.carriage_mass: 1.08 kg, robot.platform_mass: 0.6 kg,
          robot.arm_mass: 0.18 kg, robot.valve_conductance: 2.3375e-8}
    expect:
      - {metric: e3d_max, max: 0.0270}
      - {always: "robot.health[0]", min: 0, max: 0}
