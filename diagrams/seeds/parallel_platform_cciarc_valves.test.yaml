# Diagram tests of the CCIARC on the valve-driven muscle platform (parallel_platform_cciarc_valves.yaml).
# Measured (hysteresis 5 %, assumed): eM roll / pitch 0.458 / 0.440 deg, eM z 1.73 mm; the paper
# reports 0.2412 / 0.1703 deg, 0.572 mm on its rig. The bands are regression bounds with a 10 %
# margin, not the paper's figures; the result moves strongly with the assumed braid friction (0 %:
# 1.11 deg, 10 %: 4.23 deg; docs/seeds/parallel_platform.md, "On valve-driven muscles").
diagram: parallel_platform_cciarc_valves.yaml
cases:
  - name: valve-driven muscles, 5 % braid friction, within the measured bounds
    expect:
      - {metric: eM_roll, max: 0.0088}
      - {metric: eM_pitch, max: 0.0085}
      - {metric: eM_z, max: 0.0019}
      - {always: "plant.health[0]", min: 0, max: 0}
      - {always: "v_cmd.y[0]", min: 0, max: 10}
