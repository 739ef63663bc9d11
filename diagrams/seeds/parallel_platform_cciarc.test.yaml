# Diagram tests of seed 003's CCIARC on the emulated platform: bands on the eq (42) indices over the
# last two periods (30-50 s), computed on the emulator's true_pose. The CCIARC bands are about twice
# the measured values (sinusoids: |eM| = 0.0033 / 0.0039 deg, 0.049 mm; em = 0.0002 / 0.0003 deg,
# 0.0115 mm), far inside the paper's |eM| = [0.2412 deg, 0.1703 deg, 0.5720 mm], em = [0.0316 deg,
# 0.0275 deg, 0.1564 mm]; on the multi-sine (the paper's numbers are for its pseudo-random signal)
# the band is the paper's value or twice the measured one, whichever is smaller. Each ablation case
# asserts that the removed part really costs accuracy (seed 003 Fig. 6), on metrics where the
# measured gap is at least 1.5x (see docs/seeds/parallel_platform.md, tools/ablation_platform.sh).
diagram: parallel_platform_cciarc.yaml
cases:
  - name: CCIARC tracks the sinusoids within its bands
    expect:
      - {metric: eM_roll, min: 1.0e-7, max: 1.2e-4}     # 0.0069 deg (paper 0.2412 deg)
      - {metric: eM_pitch, min: 1.0e-7, max: 1.4e-4}    # 0.0080 deg (paper 0.1703 deg)
      - {metric: eM_z, min: 1.0e-7, max: 1.0e-4}        # 0.10 mm    (paper 0.5720 mm)
      - {metric: em_roll, min: 1.0e-8, max: 8.0e-6}     # 0.00046 deg (paper 0.0316 deg)
      - {metric: em_pitch, min: 1.0e-8, max: 1.0e-5}    # 0.00057 deg (paper 0.0275 deg)
      - {metric: em_z, min: 1.0e-8, max: 2.5e-5}        # 0.025 mm   (paper 0.1564 mm)
      # muscle pressures inside the DMSP-40's 0..6 bar with margin, the cylinder at its 2 bar
      - {always: "plant.pressure[0]", min: 0, max: 4.0e5, from: 5 s}
      - {always: "plant.pressure[1]", min: 0, max: 4.0e5, from: 5 s}
      - {always: "plant.pressure[2]", min: 0, max: 4.0e5, from: 5 s}
      - {always: "plant.pressure[3]", min: 1.99e5, max: 2.01e5, from: 5 s}
      # the RLS estimates stay inside their projection box (seed 003 eq 28)
      - {always: "arc1.theta[0]", min: 1, max: 10}
      - {always: "arc1.theta[3]", min: 0, max: 600}
  - name: CCIARC holds its bands when the plant differs from its nominal model
    # The controller's force model is the emulator's nominal one; here the plate is 20 % heavier,
    # the muscle pressure lag 20 % slower and the muscle damping 25 % lower than that model
    # (measured: eM 0.0041 / 0.0040 deg, 0.052 mm; em 0.0003 / 0.0003 deg, 0.013 mm).
    set: {plant.plate_mass: 12 kg, plant.tau_muscle: 60 ms, plant.muscle_damping: 150}
    expect:
      - {metric: eM_roll, max: 1.2e-4}
      - {metric: eM_pitch, max: 1.4e-4}
      - {metric: eM_z, max: 1.0e-4}
      - {metric: em_roll, max: 8.0e-6}
      - {metric: em_pitch, max: 1.0e-5}
      - {metric: em_z, max: 2.5e-5}
  - name: CCIARC on the multi-sine is inside the paper's pseudo-random indices
    set: {ref/mode.value: [1]}
    expect:
      - {metric: eM_roll, max: 9.6e-4}    # 0.055 deg (measured 0.0275; paper 0.2412 deg)
      - {metric: eM_pitch, max: 1.0e-3}   # 0.057 deg (measured 0.0286; paper 0.1703 deg)
      - {metric: eM_z, max: 5.72e-4}      # the paper's 0.572 mm (measured 0.402 mm)
      - {metric: em_roll, max: 2.7e-4}    # 0.0156 deg (measured 0.0078; paper 0.0316 deg)
      - {metric: em_pitch, max: 2.5e-4}   # 0.0142 deg (measured 0.0071; paper 0.0275 deg)
      - {metric: em_z, max: 1.564e-4}     # the paper's 0.1564 mm (measured 0.124 mm)
  - name: PD (Fig. 6) is worse than CCIARC's bounds
    set: {pd_mode.value: [1]}
    expect:
      - {metric: eM_roll, min: 7.0e-4}    # measured 0.083 deg = 1.45e-3 rad > CCIARC band 1.2e-4
      - {metric: eM_pitch, min: 7.0e-4}   # measured 0.085 deg
      - {metric: em_z, min: 3.0e-4}       # measured 0.68 mm > CCIARC band 0.025 mm
  - name: without the cross coupling (IARC) the mean roll and pitch errors grow
    set: {cc.eta: 0}
    expect:
      - {metric: em_roll, min: 1.5e-5}    # measured 0.0014 deg = 2.4e-5 rad > CCIARC band 8e-6
      - {metric: em_pitch, min: 1.5e-5}   # measured 0.0015 deg = 2.6e-5 rad > CCIARC band 1e-5
  - name: without the integral feedback (CCARC) the height error grows
    set: {arc1.ki: 0, arc2.ki: 0, arc3.ki: 0}
    expect:
      - {metric: em_z, min: 4.0e-5}       # measured 0.071 mm > CCIARC band 0.025 mm
      - {metric: eM_z, min: 1.0e-4}       # measured 0.144 mm > CCIARC band 0.10 mm
  # The uncertainty envelope's worst corner (docs/seeds/parallel_platform.md), measured eM_roll
  # 0.199 mrad, eM_z 0.29 mm: far inside the paper's figures (on a plant that is the controller's
  # own model; see there).
  - name: "envelope corner (5 bar, friction x1.3, mass x1.2, valve time constants x1.18)"
    set: {plant.supply_pressure_gauge: 5 bar, plant.cylinder_friction: 26 N, plant.cylinder_viscous: 65, plant.plate_mass: 12 kg,
          plant.piston_mass: 1.2 kg, plant.plate_inertia: 0.192, plant.tau_muscle: 59 ms, plant.tau_cylinder: 236 ms}
    expect:
      - {metric: eM_roll, max: 0.00022}
      - {metric: eM_z, max: 0.00032}
      - {metric: eM_roll, max: 0.0042}   # the paper's 0.2412 deg
