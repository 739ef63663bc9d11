# The same loop with kp 40 -> 60 V/m: what an online change swaps in (README: Online change).
# Position control of one emulated Festo DGC-25-500 (seed 000's cylinder, MPYE valve, 6 bar) by a
# PID: the diagram an online change starts from (README: Online change). The PID's state is
# retained, so a restart of `plcrt run --retain FILE` resumes with its integral.
# Gains set by hand (no claim of a paper). A plain PID on this stick-slip plant hunts around the
# goal by several mm (the seed diagrams carry the compensation that fixes that); the example is
# here for the online change and the retained integral, not for its accuracy. The valve command
# is 5 V (closed centre) + u, u limited to +-2.5 V.
plcrt: 1
name: cylinder_pid_kp60
doc: PID position loop on the emulated DGC-25-500; setpoint 0.25 -> 0.30 m at 0.2 s, -> 0.20 m at 2.5 s.
period: 1 ms
duration: 4 s
retain: [pid]

blocks:
  setpoint:
    type: lookup.table1d
    breakpoints: [0, 0.2, 0.201, 2.5, 2.501, 10]
    values: [0.25, 0.25, 0.30, 0.30, 0.20, 0.20]
    in: time.y
  time: {type: signal.ramp, slope: 1}
  pid:
    type: control.pid
    kp: 60
    ki: 20
    kd: 0.8
    tf: 5 ms
    u_min: -2.5
    u_max: 2.5
    in: {r: setpoint.y, y: cyl.position}
  centre: {type: math.constant, value: 5}
  cmd: {type: math.sum, signs: "++", in: [centre.y, pid.u]}

io:
  cyl:
    type: emulator.cylinder
    preset: dgc25_500
    valve: mpye
    supply_pressure_gauge: 6 bar
    temperature: 20 degC
    initial_position: 0.5
    substeps: 10
    seed: 1
    in: {valve_cmd: cmd.y}

metrics:
  final_error: {final: setpoint.y, minus: cyl.true_position}
  max_error_after_move: {max_abs: setpoint.y, minus: cyl.true_position, from: 1.5 s, to: 2.5 s}
