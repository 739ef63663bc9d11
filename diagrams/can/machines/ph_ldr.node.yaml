# `plcrt canopen-node diagrams/can/machines/ph_ldr.node.yaml --bus vcan0 --bus lab=vcan1`: the
# PH-LDR behind its CANopen devices, stepped once per SYNC of the field bus.
plant: {include: ph_ldr.plant.yaml}
map: {include: ph_ldr.canmap.yaml}
period: 1 ms
