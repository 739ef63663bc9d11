# rodless_stage_three_phase.yaml with its I/O over CANopen, the machine emulated in the same process behind its devices
# on in-memory buses (deterministic, on the virtual clock: `plcrt sim` runs it). Only `stage`
# is rebound; the blocks are the seed diagram's.
station: rodless_stage_three_phase_mem
diagram: ../seeds/rodless_stage_three_phase.yaml
io:
  stage:
    type: canopen.master
    map: {include: machines/rodless_stage.canmap.yaml}
    emulate: {plant: {include: machines/rodless_stage_three_phase.plant.yaml}}
