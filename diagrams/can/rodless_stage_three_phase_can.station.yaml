# rodless_stage_three_phase.yaml over SocketCAN: `stage` is the CANopen master of the machine's bus (vcan0 here, can0 on
# the rig); the machine is `plcrt canopen-node machines/rodless_stage_three_phase.node.yaml --bus vcan0` in another
# process (or the real one). The blocks are the seed diagram's, untouched.
station: rodless_stage_three_phase_can
diagram: ../seeds/rodless_stage_three_phase.yaml
io:
  stage:
    type: canopen.master
    map: {include: machines/rodless_stage.canmap.yaml}
    bus: vcan0
realtime:
  overrun: log
  watchdog_periods: 50
