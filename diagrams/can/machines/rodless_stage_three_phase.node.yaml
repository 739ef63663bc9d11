# `plcrt canopen-node diagrams/can/machines/rodless_stage_three_phase.node.yaml --bus vcan0`: the machine of
# ../rodless_stage_three_phase_can.station.yaml behind its CANopen devices, stepped once per SYNC.
plant: {include: rodless_stage_three_phase.plant.yaml}
map: {include: rodless_stage.canmap.yaml}
period: 1 ms
