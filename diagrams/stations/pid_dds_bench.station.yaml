# pid_dds.station.yaml for the command round-trip benchmark (tools/bench_dds.sh): the same
# diagram, telemetry and lists, but a rate limit of 10,000 commands per second, so that
# `plcrt set --repeat N`, which sends each command as soon as the last one is answered, is not
# refused past the default budget of 20 (a refused command would be measured on a shorter path).
station: pid_dds_bench
diagram: ../examples/pid_fopdt.yaml
dds:
  domain: 0
  telemetry:
    signals: [setpoint.y, pid.u, plant.y]
    decimate: 10
    batch: 10
  writable: [pid.kp, pid.ki, pid.kd]
  forcible: [setpoint.y]
  rate_limit: 10000
