# The PH-LDR helix of seed 000 with its I/O over CANopen, the machine emulated in the same
# process behind its devices on in-memory buses: the whole CAN path (SDO configuration, PDOs,
# SYNC, heartbeats) on the virtual clock, deterministic. `plcrt sim` runs it like a diagram.
# The blocks are the seed diagram's, untouched: only `robot` is rebound.
station: ph_ldr_helix_mem
diagram: ../seeds/ph_ldr_helix.yaml
io:
  robot:
    type: canopen.master
    map: {include: machines/ph_ldr.canmap.yaml}
    emulate: {plant: {include: machines/ph_ldr.plant.yaml}}
