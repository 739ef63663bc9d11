# `plcrt canopen-node diagrams/can/machines/angle_manipulator.node.yaml --bus vcan0`: the machine of
# ../angle_manipulator_lqr_can.station.yaml behind its CANopen devices, stepped once per SYNC.
plant: {include: angle_manipulator.plant.yaml}
map: {include: angle_manipulator.canmap.yaml}
period: 1 ms
