# Diagram tests of the PID loop example. Run: plcrt test diagrams/examples/pid_fopdt.test.yaml
diagram: pid_fopdt.yaml
cases:
  - name: setpoint step settles within 2 percent in under a second
    expect:
      - {settles: plant.y, target: 1.0, band: 0.02, by: 1.0 s}
      - {always: plant.y, min: -0.001, max: 1.05}
      - {at: 3 s, signal: plant.y, value: 1.0, tol: 0.001}
      - {metric: overshoot, max: 0.02}
  - name: before the step nothing moves
    expect:
      - {always: plant.y, min: 0, max: 0, to: 99 ms}
      - {always: pid.u, min: 0, max: 0, to: 99 ms}
  - name: output limits hold with an aggressive gain
    set: {pid.kp: 50}
    expect:
      - {always: pid.u, min: -5, max: 5}
      - {eventually: pid.saturated, min: 1, by: 200 ms}
  - name: a ramp is tracked with the type-1 loop's velocity error
    # PID with one integrator on a type-0 plant: the ramp error settles at slope / Kv with
    # Kv = plant gain * ki = 2 * 2 = 4, so 0.5 / 4 = 0.125 (independent of kp and kd).
    duration: 6 s
    stimuli:
      setpoint.y: {linear: [[0, 0], [1 s, 0], [6 s, 2.5]]}
    expect:
      - {at: 5.9 s, signal: setpoint.y, value: 2.45, tol: 1e-9}
      - {max_error: plant.y, reference: setpoint.y, max: 0.126, from: 3 s}
      - {eventually: pid.u, min: 1.0, by: 5 s}
