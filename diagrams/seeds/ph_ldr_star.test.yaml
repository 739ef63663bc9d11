# Diagram tests of the PH-LDR star loop (seed 000 §5.1), the paper's fuzzy-PID + NNPC, on the
# emulator's defaults: the rig's MPYE-5-1/8-HF on the device model (700 l/min, spool, 2 %
# overlap), energy chambers, SDE1 sensors and the module's friction (50 N / 35 N, 11.6 N s/m).
# The paper measured e_3D <= 6.5 mm, axes within 6.0 / 5.8 / 6.0 mm (§5.1). Retuned on this plant
# by the method the axis subsystem documents, the paper's structure does not reach them: a
# stick-slip limit cycle of about 7 Hz stays (docs/seeds/ph_ldr.md). The bounds below are the
# measured figures with a small regression margin; ph_ldr_star_lqr.test.yaml asserts the paper's
# figures for the controller that goes beyond the paper.
# Measured (24 degC): e3D 11.76, axes 10.21 / 11.14 / 12.04 mm; 28 degC: 10.65, 10.20 / 10.33 / 10.51 mm.
diagram: ph_ldr_star.yaml
cases:
  - name: fuzzy-PID + NNPC at 24 degC, short of the paper's 6.5 mm by its stick-slip
    expect:
      - {metric: e3d_max, max: 0.0127}
      - {metric: e1_max, max: 0.0115}
      - {metric: e2_max, max: 0.0125}
      - {metric: e3_max, max: 0.0130}
      - {always: "cmd.y[0]", min: 0, max: 10}
      - {always: "cmd.y[1]", min: 0, max: 10}
      - {always: "cmd.y[2]", min: 0, max: 10}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: the same controller at 28 degC (the NNPC's temperature input)
    set: {robot.temperature: 28 degC}
    expect:
      - {metric: e3d_max, max: 0.0117}
      - {metric: e1_max, max: 0.0134}
      - {metric: e2_max, max: 0.0114}
      - {metric: e3_max, max: 0.0118}
  - name: the approach ends at P1 and the loop closes there
    expect:
      - {at: 3 s, signal: "ref.p[0]", value: 0.10, tol: 1e-9}
      - {at: 3 s, signal: "ref.p[2]", value: -0.60, tol: 1e-9}
      - {max_error: "robot.true_p[0]", reference: "ref.p[0]", max: 0.0125, from: 3 s}   # measured 11.4 mm
      - {max_error: "robot.true_p[1]", reference: "ref.p[1]", max: 0.0116, from: 3 s}   # measured 10.5 mm
  - name: without pre-compensation every reversal sticks, four times the error
    # The pre-compensation carries the motion: with the valve's median 5 V in its place e_3D is
    # 42.4 mm (measured); with eq (31) instead of the NNPC 10.1 mm.
    set: {precomp.value: 0}
    expect:
      - {metric: e3d_max, min: 0.030}
  - name: the linear pre-compensation of eq (31) does as well as the NNPC trained on it
    set: {precomp.value: 1}
    expect:
      - {metric: e3d_max, max: 0.0112}    # measured 10.1 mm
  # The uncertainty envelope (docs/seeds/ph_ldr.md, tools/sweep_envelope.sh): its worst corner,
  # with a 10 % regression margin. Every one of the 729 corners runs to the end (the NNPC's
  # temperature held to its training range; without that hold, 68 corners at 35 degC went
  # unstable), none within the paper's 6.5 mm.
  - name: "envelope corner (5 bar, 35 degC, friction x1.3, mass x1.2, valve x0.85): e3D 21.5 mm measured"
    set: {robot.supply_pressure_gauge: 5 bar, robot.temperature: 35 degC, robot.static_friction: 65 N,
          robot.coulomb_friction: 45.5 N, robot.viscous_friction: 15.08, robot.carriage_mass: 1.08 kg, robot.platform_mass: 0.6 kg,
          robot.arm_mass: 0.18 kg, robot.valve_conductance: 2.3375e-8}
    expect:
      - {metric: e3d_max, max: 0.0237}
      - {always: "robot.health[0]", min: 0, max: 0}
  - name: "the NNPC's temperature held to its training range: 35 degC at 7 bar with friction x0.7 stays stable"
    # Without clamp_temperature this corner leaves the workspace at 1.75 s (an FK fault).
    set: {robot.supply_pressure_gauge: 7 bar, robot.temperature: 35 degC, robot.payload: 0.5 kg, robot.static_friction: 35 N,
          robot.coulomb_friction: 24.5 N, robot.viscous_friction: 8.12, robot.valve_conductance: 2.3375e-8}
    expect:
      - {metric: e3d_max, max: 0.020}
      - {always: "robot.health[0]", min: 0, max: 0}
