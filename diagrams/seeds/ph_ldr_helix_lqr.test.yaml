# Diagram tests of the force-state LQR on the corrected PH-LDR emulator, helix (ph_ldr_helix_lqr.yaml),
# with the star's weights. The paper's fuzzy-PID + NNPC leaves the workspace on this plant; this
# holds, at e3D 17.1 mm (seed 1; 15.7 mm median over noise seeds 1-6) against the paper's
# 6.1 mm: regression bounds with a 10 % margin (docs/seeds/ph_ldr.md, "On the corrected emulator").
diagram: ph_ldr_helix_lqr.yaml
cases:
  - name: the helix on the corrected emulator, stable and within the measured bounds
    expect:
      - {metric: e3d_max, max: 0.0188}
      - {metric: e1_max, max: 0.0171}
      - {metric: e2_max, max: 0.0160}
      - {metric: e3_max, max: 0.0167}
      - {always: "robot.health[0]", min: 0, max: 0}
