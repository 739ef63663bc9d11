# Diagram tests of the CCIARC with flow-inverting muscle pressure control on the valve-driven
# platform (parallel_platform_cciarc_flowinv.yaml). At the assumed 5 % braid friction it meets
# seed 003's figures (measured eM 0.166 / 0.136 deg, 0.328 mm, em 0.023 / 0.023 deg, 0.062 mm
# against 0.2412 / 0.1703 deg, 0.572 mm and 0.0316 / 0.0275 deg, 0.156 mm), so those are the bands;
# without braid friction too. At 10 % it does not (eM pitch 2.96 deg): that case is a regression
# bound with a 10 % margin (measured on the plant's ROS2 integration; RK4 at 5 substeps, the
# default before, under-resolved the stiff braid friction there: docs/plants.md) (docs/seeds/parallel_platform.md, "Flow-inverting pressure control").
diagram: parallel_platform_cciarc_flowinv.yaml
cases:
  - name: 5 % braid friction, the paper's figures
    expect:
      - {metric: eM_roll, max: 0.0042097}    # 0.2412 deg
      - {metric: eM_pitch, max: 0.0029723}   # 0.1703 deg
      - {metric: eM_z, max: 0.000572}
      - {metric: em_roll, max: 0.00055152}   # 0.0316 deg
      - {metric: em_pitch, max: 0.00047997}  # 0.0275 deg
      - {metric: em_z, max: 0.000156}
      - {always: "plant.health[0]", min: 0, max: 0}
      - {always: "v_cmd.y[0]", min: 0, max: 10}
  - name: no braid friction, the paper's figures
    set: {plant.hysteresis: 0}
    expect:
      - {metric: eM_roll, max: 0.0042097}
      - {metric: eM_pitch, max: 0.0029723}
      - {metric: eM_z, max: 0.000572}
      - {metric: em_roll, max: 0.00055152}
      - {metric: em_pitch, max: 0.00047997}
      - {metric: em_z, max: 0.000156}
  - name: "10 % braid friction: eM pitch 2.96 deg, eM z 6.24 mm measured (not the paper's)"
    set: {plant.hysteresis: 0.1}
    expect:
      - {metric: eM_pitch, max: 0.0569}
      - {metric: eM_z, max: 0.00687}
      - {always: "plant.health[0]", min: 0, max: 0}
