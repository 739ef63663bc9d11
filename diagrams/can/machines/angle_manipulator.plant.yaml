# The angle manipulator of seed 002 as diagrams/seeds/angle_manipulator_lqr.yaml's `plant`.
type: emulator.angle_manipulator
initial_angle: -90 deg
