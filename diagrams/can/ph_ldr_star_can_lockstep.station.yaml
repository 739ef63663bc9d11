# The PH-LDR star over SocketCAN in lockstep, for `plcrt sim` (the virtual clock) against
# `plcrt canopen-node machines/ph_ldr.node.yaml --bus vcan0 --bus lab=vcan1` in another process:
# each scan waits (sync_wait) for the TPDOs answering the last SYNC, so the run is as
# deterministic as ph_ldr_star_mem and gives its metrics bit for bit (tools/check_can_vm.sh).
# Heartbeats are timed in wall time by the node and in virtual time here: the timeout is long.
# Not for `plcrt run`: a real-time scan must never wait.
station: ph_ldr_star_can_lockstep
diagram: ../seeds/ph_ldr_star.yaml
io:
  robot:
    type: canopen.master
    map: {include: machines/ph_ldr.canmap.yaml}
    buses: {field: vcan0, lab: vcan1}
    sync_wait: 5 s
    sdo_timeout: 5 s
    heartbeat_timeout: 60 s
