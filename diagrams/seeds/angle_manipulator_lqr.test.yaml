# Diagram tests of the seed 002 §2 LQR angle manipulator (180 deg step -90 -> +90 deg at 0.2 s).
# Run: plcrt test diagrams/seeds/angle_manipulator_lqr.test.yaml   (each case simulates 4-6 s of a
# 1 ms loop; the whole file runs in well under a second).
# Paper (seed 002 §2.2): "response time is inside 2 s for the 180 deg control angle range".
# All bounds are on ground truth (plant.true_*). Angles in rad: target pi/2 = 1.5707963;
# 2 % of 180 deg = 0.0628 rad; the end stops are at +-(stroke/2)/lever = +-1.6667 rad.
diagram: angle_manipulator_lqr.yaml
cases:
  - name: nominal 5 kg, the 180 deg move settles within 2 percent inside the paper's 2 s
    expect:
      - {metric: settle_2pct, max: 2.0}          # the paper's bound
      - {metric: settle_2pct, max: 1.6}          # ours (measured 1.46 s): regression margin
      - {metric: final_error, max: 1.0e-3}       # about 6 encoder counts (measured 8e-5 rad)
      - {metric: overshoot, max: 0.0087}         # no overshoot beyond 0.5 deg
      - {settles: plant.true_angle, target: 1.5707963, band: 0.0628, by: 2.2 s}
      # valve commands inside the MPYE range, and the module never flags them out of range
      - {always: u_sat.y, min: 0, max: 10}
      - {metric: valve_min, min: 0}
      - {metric: valve_max, max: 10}
      - {always: "plant.health[1]", min: 0, max: 0}
      # the arm stays clear of both end stops (+-1.6667 rad)
      - {always: plant.true_angle, min: -1.5758, max: 1.5795}
      # the encoder-difference rate estimate follows the true rate (peak 5.8 rad/s)
      - {max_error: rate.y, reference: plant.true_rate, max: 0.4}

  - name: nothing moves before the setpoint change
    expect:
      - {always: plant.true_angle, min: -1.5718, max: -1.5698, to: 199 ms}
      - {always: u_sat.y, min: 4.99, max: 5.01, to: 199 ms}

  - name: a 10 kg gripper with the 5 kg gains still settles inside 2 s and misses the end stop
    # The model (a13) is not redesigned: a robustness check of the weights chosen.
    set: {plant.mass: 10 kg}
    expect:
      - {metric: settle_2pct, max: 2.0}          # measured 1.22 s
      - {metric: overshoot, max: 0.035}          # measured 0.018 rad
      - {always: plant.true_angle, max: 1.62}
      - {metric: final_error, max: 1.0e-3}

  - name: a 2 kg gripper with the 5 kg gains settles inside 2 s without overshoot
    set: {plant.mass: 2 kg}
    expect:
      - {metric: settle_2pct, max: 2.0}          # measured 1.55 s
      - {metric: overshoot, max: 0.0087}

  - name: the paper's cost without a rate weight (r1 = 0) is faster but overshoots
    # eq (2.1.4) has no x1 term; the loop then has damping 0.71. Why the diagram adds r1 = 8.
    set: {lqr.q: [[0, 0, 0], [0, 100, 0], [0, 0, 1]]}
    expect:
      - {metric: settle_2pct, max: 1.0}          # measured 0.81 s
      - {metric: overshoot, min: 0.025, max: 0.0628}   # measured 0.043 rad (2.5 deg)

  - name: with r1 = 0 a 6 kg gripper runs into the end stop
    set: {lqr.q: [[0, 0, 0], [0, 100, 0], [0, 0, 1]], plant.mass: 6 kg}
    expect:
      - {eventually: plant.true_angle, min: 1.66, by: 2 s}   # stop at 1.6667 (measured 1.669)

  - name: a 10x smaller angle weight (r2 = 10) is slower than the paper but still converges
    set: {lqr.q: [[8, 0, 0], [0, 10, 0], [0, 0, 1]]}
    duration: 6 s
    expect:
      - {metric: settle_2pct, min: 3.0, max: 5.0}   # measured 3.84 s
      - {metric: overshoot, max: 0.0087}

  # The uncertainty envelope's slowest corner (docs/seeds/angle_manipulator.md): the paper's
  # 2 s holds there (measured 1.52 s).
  - name: "envelope corner (5 bar, 20 degC, friction x1.3, valve x0.85) settles inside the paper's 2 s"
    set: {plant.supply_pressure_gauge: 5 bar, plant.temperature: 20 degC, plant.viscous: 0.65, plant.valve_conductance: 5.27e-9}
    expect:
      - {metric: settle_2pct, max: 2.0}
      - {metric: settle_2pct, max: 1.65}
      - {metric: final_error, max: 1.0e-3}
