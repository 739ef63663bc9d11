# angle_manipulator_lqr.yaml over SocketCAN: `plant` is the CANopen master of the machine's bus (vcan0 here, can0 on
# the rig); the machine is `plcrt canopen-node machines/angle_manipulator.node.yaml --bus vcan0` in another
# process (or the real one). The blocks are the seed diagram's, untouched.
station: angle_manipulator_lqr_can
diagram: ../seeds/angle_manipulator_lqr.yaml
io:
  plant:
    type: canopen.master
    map: {include: machines/angle_manipulator.canmap.yaml}
    bus: vcan0
realtime:
  overrun: log
  watchdog_periods: 50
