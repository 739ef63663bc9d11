# The threaded planner: its outputs reach the loop one planner period (20 ms) after the same
# planner on the scan thread would deliver them (140 ms there: the step at 100 ms, then one
# period of each filter's delay), and the loop settles as the plain one does.
diagram: threaded_planner.yaml
cases:
  - name: the planner's setpoint arrives one period late, then the loop settles
    expect:
      - {always: ref.y, min: 0, max: 0, to: 159 ms}
      - {at: 160 ms, signal: ref.y, value: 0.015581700278753777, tol: 0}
      - {at: 179 ms, signal: ref.y, value: 0.015581700278753777, tol: 0}
      - {metric: settle_2pct, max: 1.4}
      - {metric: overshoot, max: 0.01}
      - {at: 2.999 s, signal: plant.y, value: 1.0, tol: 0.001}
