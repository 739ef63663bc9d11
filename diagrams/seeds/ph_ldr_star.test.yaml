# Diagram tests of the PH-LDR star loop (seed 000 §5.1). Bands: the paper's measured figures
# (e_3D <= 6.5 mm, axes within 6.0 / 5.8 / 6.0 mm, §5.1), on the emulator's ground truth.
# Measured (24 degC): e3D 4.18, axes 4.82 / 4.76 / 5.19 mm; 28 degC: 4.54, 4.34 / 4.11 / 4.66 mm.
diagram: ph_ldr_star.yaml
cases:
  - name: fuzzy-PID + NNPC at 24 degC within the paper's figures
    expect:
      - {metric: e3d_max, max: 0.0065}
      - {metric: e1_max, max: 0.0060}
      - {metric: e2_max, max: 0.0058}
      - {metric: e3_max, max: 0.0060}
      - {always: "cmd.y[0]", min: 0, max: 10}
      - {always: "cmd.y[1]", min: 0, max: 10}
      - {always: "cmd.y[2]", min: 0, max: 10}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: the same controller at 28 degC (the NNPC's temperature input) still within them
    set: {robot.temperature: 28 degC}
    expect:
      - {metric: e3d_max, max: 0.0065}
      - {metric: e1_max, max: 0.0060}
      - {metric: e2_max, max: 0.0058}
      - {metric: e3_max, max: 0.0060}
  - name: the approach ends at P1 and the loop closes there
    expect:
      - {at: 3 s, signal: "ref.p[0]", value: 0.10, tol: 1e-9}
      - {at: 3 s, signal: "ref.p[2]", value: -0.60, tol: 1e-9}
      - {max_error: "robot.true_p[0]", reference: "ref.p[0]", max: 0.0065, from: 3 s}
      - {max_error: "robot.true_p[1]", reference: "ref.p[1]", max: 0.0065, from: 3 s}
  - name: without pre-compensation the turnaround delay costs more than the paper's bound
    # The NNPC is what brings the errors under 6.5 mm: with the valve's median 5 V in its place
    # the stick at each reversal gives e_3D 9.30 mm (measured).
    set: {precomp.value: 0}
    expect:
      - {metric: e3d_max, min: 0.0075}
  # The uncertainty envelope (docs/seeds/ph_ldr.md, tools/sweep_envelope.sh): its worst
  # corners as measured, with a 10 % regression margin. The paper's 6.5 mm is not met there.
  - name: "envelope corner (5 bar, 35 degC, 0.5 kg, friction x0.7, mass x1.1, valve x1.15): e3D 10.6 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 35 degC, robot.payload: 0.5 kg, robot.static_friction: 21 N,
          robot.coulomb_friction: 17.5 N, robot.viscous_friction: 35, robot.carriage_mass: 0.99 kg, robot.platform_mass: 0.55 kg,
          robot.arm_mass: 0.165 kg, robot.valve_conductance: 7.13e-9}
    expect:
      - {metric: e3d_max, max: 0.0117}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: "envelope corner (5 bar, 27.5 degC, 0.5 kg, friction x1.3, valve x0.85): e2 11.6 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 27.5 degC, robot.payload: 0.5 kg, robot.static_friction: 39 N,
          robot.coulomb_friction: 32.5 N, robot.viscous_friction: 65, robot.valve_conductance: 5.27e-9}
    expect:
      - {metric: e2_max, max: 0.0128}
      - {metric: e3d_max, max: 0.0098}
