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
