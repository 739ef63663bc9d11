# angle_manipulator_lqr.yaml with its I/O over CANopen, the machine emulated in the same process behind its devices
# on in-memory buses (deterministic, on the virtual clock: `plcrt sim` runs it). Only `plant`
# is rebound; the blocks are the seed diagram's.
station: angle_manipulator_lqr_mem
diagram: ../seeds/angle_manipulator_lqr.yaml
io:
  plant:
    type: canopen.master
    map: {include: machines/angle_manipulator.canmap.yaml}
    emulate: {plant: {include: machines/angle_manipulator.plant.yaml}}
