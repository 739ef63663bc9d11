# The muscle platform of seed 003 as diagrams/seeds/parallel_platform_cciarc.yaml's `plant`: the
# muscles as ideal pressure sources (that diagram commands pressures).
type: emulator.muscle_platform
initial_pose: [0, 0.13962634, 0.55]
drive: pressure
hysteresis: 0
