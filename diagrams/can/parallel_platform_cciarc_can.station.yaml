# parallel_platform_cciarc.yaml over SocketCAN: `plant` is the CANopen master of the machine's bus (vcan0 here, can0 on
# the rig); the machine is `plcrt canopen-node machines/muscle_platform.node.yaml --bus vcan0` in another
# process (or the real one). The blocks are the seed diagram's, untouched.
station: parallel_platform_cciarc_can
diagram: ../seeds/parallel_platform_cciarc.yaml
io:
  plant:
    type: canopen.master
    map: {include: machines/muscle_platform.canmap.yaml}
    bus: vcan0
realtime:
  overrun: log
  watchdog_periods: 50
