# The PID example on a DDS domain (docs/dds.md): `plcrt run` publishes its telemetry, statistics
# and fault state, and takes `plcrt set` for the PID's gains and `plcrt force` for the setpoint.
station: pid_dds
diagram: ../examples/pid_fopdt.yaml
dds:
  domain: 0
  telemetry:
    signals: [setpoint.y, pid.u, plant.y]
    decimate: 10
    batch: 10
  writable: [pid.kp, pid.ki, pid.kd]
  forcible: [setpoint.y]
  rate_limit: 20
