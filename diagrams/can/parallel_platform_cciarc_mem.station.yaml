# parallel_platform_cciarc.yaml with its I/O over CANopen, the machine emulated in the same process behind its devices
# on in-memory buses (deterministic, on the virtual clock: `plcrt sim` runs it). Only `plant`
# is rebound; the blocks are the seed diagram's.
station: parallel_platform_cciarc_mem
diagram: ../seeds/parallel_platform_cciarc.yaml
io:
  plant:
    type: canopen.master
    map: {include: machines/muscle_platform.canmap.yaml}
    emulate: {plant: {include: machines/muscle_platform.plant.yaml}}
