# `plcrt canopen-node diagrams/can/machines/rodless_stage_fuzzy.node.yaml --bus vcan0`: the machine of
# ../rodless_stage_fuzzy_can.station.yaml behind its CANopen devices, stepped once per SYNC.
plant: {include: rodless_stage_fuzzy.plant.yaml}
map: {include: rodless_stage.canmap.yaml}
period: 1 ms
