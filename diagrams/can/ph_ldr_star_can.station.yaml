# The PH-LDR star of seed 000 over SocketCAN: `robot` is the CANopen master of the field bus
# (vcan0 here, can0 on the rig) and of the lab bus that carries the ground truth. The machine is
# `plcrt canopen-node machines/ph_ldr.node.yaml --bus vcan0 --bus lab=vcan1` in another
# process (or the real rig). The blocks are the seed diagram's, untouched.
station: ph_ldr_star_can
diagram: ../seeds/ph_ldr_star.yaml
io:
  robot:
    type: canopen.master
    map: {include: machines/ph_ldr.canmap.yaml}
    buses: {field: vcan0, lab: vcan1}
realtime:
  overrun: log
  watchdog_periods: 50
