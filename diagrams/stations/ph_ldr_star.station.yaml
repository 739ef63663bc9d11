# The PH-LDR star of seed 000 as a station: what /etc/plcrt/<name>.station.yaml holds on the
# industrial PC. Here the machine is the in-process emulator at 28 degC (seed 000's second
# temperature); a station for the real rig rebinds `robot` to its I/O modules instead.
station: ph_ldr_star
diagram: ../seeds/ph_ldr_star.yaml
io:
  robot: {type: emulator.ph_ldr, temperature: 28 degC}
realtime:
  priority: 80
  lock_memory: true
  overrun: log
  watchdog_periods: 20
