# A PID loop on a first-order-plus-dead-time plant: the smallest complete diagram.
plcrt: 1
name: pid_fopdt
doc: Setpoint step at 0.1 s; PID with derivative on the measurement and anti-windup.
period: 1 ms
duration: 4 s

blocks:
  setpoint: {type: signal.step, time: 100 ms, final: 1.0}
  pid:
    type: control.pid
    kp: 1.2
    ki: 2.0
    kd: 0.05
    u_min: -5
    u_max: 5
    in: {r: setpoint.y, y: plant.y}
  plant: {type: plant.fopdt, gain: 2.0, tau: 0.5 s, delay: 50 ms, in: pid.u}

metrics:
  overshoot: {max: plant.y, minus: setpoint.y, from: 100 ms}
  settle_2pct: {settling_time: plant.y, target: 1.0, band: 0.02, from: 100 ms}
  final: {final: plant.y}
  iae_mean: {mean_abs: setpoint.y, minus: plant.y}
