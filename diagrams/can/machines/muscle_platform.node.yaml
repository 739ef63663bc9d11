# `plcrt canopen-node diagrams/can/machines/muscle_platform.node.yaml --bus vcan0`: the machine of
# ../parallel_platform_cciarc_can.station.yaml behind its CANopen devices, stepped once per SYNC.
plant: {include: muscle_platform.plant.yaml}
map: {include: muscle_platform.canmap.yaml}
period: 1 ms
