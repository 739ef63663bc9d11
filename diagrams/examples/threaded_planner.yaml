# A slow task on its own thread: a 20 ms planner shapes the setpoint of a 1 ms PID loop. Under
# `plcrt run` the planner's jobs run on a thread of their own at a lower priority, so a long
# planning step never delays a scan; `sim` and `test` run the same jobs inline and give the same
# numbers. The planner samples its inputs when it is released (every 20 ms) and the loop sees its
# outputs at its next release, 20 ms later (docs/runtime.md, "Threaded tasks").
plcrt: 1
name: threaded_planner
doc: Setpoint step at 0.1 s, shaped by a second-order filter in a threaded 20 ms task.
period: 1 ms
duration: 3 s
tasks:
  planner: {period: 20 ms, thread: true}

blocks:
  goal: {type: signal.step, time: 100 ms, final: 1.0}
  to_planner: {type: rate.hold, task: planner, in: goal.y}
  shape1: {type: discrete.filter1, tau: 150 ms, task: planner, in: to_planner.y}
  shape2: {type: discrete.filter1, tau: 150 ms, task: planner, in: shape1.y}
  ref: {type: rate.hold, in: shape2.y}
  pid:
    type: control.pid
    kp: 1.2
    ki: 2.0
    kd: 0.05
    u_min: -5
    u_max: 5
    in: {r: ref.y, y: plant.y}
  plant: {type: plant.fopdt, gain: 2.0, tau: 0.5 s, delay: 50 ms, in: pid.u}

metrics:
  overshoot: {max: plant.y, minus: goal.y, from: 100 ms}
  settle_2pct: {settling_time: plant.y, target: 1.0, band: 0.02, from: 100 ms}
  final: {final: plant.y}
