# Diagram tests of the seed 002 §2 LQR angle manipulator (180 deg step -90 -> +90 deg at 0.2 s)
# on the emulator's defaults: energy chambers, the MPYE-5-1/8-HF device valves, SDE1 sensors and
# the assumed seal friction (50 N breakaway, 40 N Coulomb per cylinder).
# Run: plcrt test diagrams/seeds/angle_manipulator_lqr.test.yaml   (each case simulates 4-6 s of a
# 1 ms loop; the whole file runs in well under a second).
# Paper (seed 002 §2.2): "response time is inside 2 s for the 180 deg control angle range".
# All bounds are on ground truth (plant.true_*). Angles in rad: target pi/2 = 1.5707963;
# 2 % of 180 deg = 0.0628 rad; the end stops are at +-(stroke/2)/lever = +-1.6667 rad.
# The paper's LQR settles within its 2 s but not to rest: eq (2.1.2) has no valve dynamics, and
# the pressure loop it designs (K3 B = 170 rad/s) meets the MPYE's spool (100 rad/s), its
# overlap and the SDE1's 3 ms lag, so after the move the valves limit-cycle at about 20 Hz
# (0 .. 8.6 V, +-4 bar) and the arm creeps past the target (0.017 rad at 4 s, 0.025 at 10 s,
# measured). A larger input weight quiets the valves but leaves the arm 0.07 rad short, held by
# the seal friction (rho 1.5). angle_manipulator_lqr_i.yaml (beyond the paper) settles to rest.
diagram: angle_manipulator_lqr.yaml
cases:
  - name: nominal 5 kg, the 180 deg move settles within 2 percent inside the paper's 2 s
    expect:
      - {metric: settle_2pct, max: 2.0}          # the paper's bound
      - {metric: settle_2pct, max: 1.85}         # measured 1.75 s: regression margin
      - {metric: final_error, max: 0.025}        # measured 0.017 rad, still creeping
      - {metric: overshoot, max: 0.025}          # measured 0.0185 rad
      - {settles: plant.true_angle, target: 1.5707963, band: 0.0628, by: 2.2 s}
      # valve commands inside the MPYE range, and the module never flags them out of range
      - {always: u_sat.y, min: 0, max: 10}
      - {metric: valve_min, min: 0}
      - {metric: valve_max, max: 10}
      - {always: "plant.health[1]", min: 0, max: 0}
      # the arm stays clear of both end stops (+-1.6667 rad)
      - {always: plant.true_angle, min: -1.5758, max: 1.6}
      # the encoder-difference rate estimate follows the true rate (peak 5.7 rad/s)
      - {max_error: rate.y, reference: plant.true_rate, max: 0.4}

  - name: nothing moves before the setpoint change (the pressure sensors' noise alone on the valves)
    expect:
      - {always: plant.true_angle, min: -1.5718, max: -1.5698, to: 199 ms}
      - {always: u_sat.y, min: 4.9, max: 5.1, to: 199 ms}   # measured 4.970 .. 5.039 V

  - name: a 10 kg gripper with the 5 kg gains still settles inside 2 s and misses the end stop
    # The model (a13) is not redesigned: a robustness check of the weights chosen.
    set: {plant.mass: 10 kg}
    expect:
      - {metric: settle_2pct, max: 2.0}          # measured 1.26 s
      - {metric: overshoot, max: 0.035}          # measured 0.021 rad
      - {always: plant.true_angle, max: 1.62}

  - name: a 2 kg gripper with the 5 kg gains settles inside 2 s
    set: {plant.mass: 2 kg}
    expect:
      - {metric: settle_2pct, max: 2.0}          # measured 1.76 s
      - {metric: overshoot, max: 0.035}          # measured 0.022 rad

  - name: the paper's cost without a rate weight (r1 = 0) is faster and stops farther past the target
    # eq (2.1.4) has no x1 term; the loop then has damping 0.71. Why the diagram adds r1 = 8.
    set: {lqr.q: [[0, 0, 0], [0, 100, 0], [0, 0, 1]]}
    expect:
      - {metric: settle_2pct, max: 1.0}          # measured 0.82 s
      - {metric: overshoot, min: 0.02, max: 0.0628}   # measured 0.024 rad

  - name: with r1 = 0 a 6 kg gripper overshoots by three times as much
    set: {lqr.q: [[0, 0, 0], [0, 100, 0], [0, 0, 1]], plant.mass: 6 kg}
    expect:
      - {metric: overshoot, min: 0.05, max: 0.0959}   # measured 0.062 rad; the stop is 0.0959 past
      - {always: plant.true_angle, max: 1.66}

  - name: a 10x smaller angle weight (r2 = 10) is too weak against the seal friction
    set: {lqr.q: [[8, 0, 0], [0, 10, 0], [0, 0, 1]]}
    duration: 6 s
    expect:
      - {metric: settle_2pct, min: 4.0}          # measured 5.53 s
      - {metric: final_error, min: 0.03}         # measured 0.047 rad short: stuck
      - {metric: overshoot, max: 0}

  # The uncertainty envelope's slow corner (docs/seeds/angle_manipulator.md): 5 bar, 20 degC,
  # friction x1.3 (shaft and seals), valve flow x0.85: the paper's 2 s is missed there.
  - name: "envelope corner (5 bar, 20 degC, friction x1.3, valve x0.85) misses the paper's 2 s"
    set: {plant.supply_pressure_gauge: 5 bar, plant.temperature: 20 degC, plant.viscous: 0.65, plant.static_friction: 65 N,
          plant.coulomb_friction: 52 N, plant.valve_conductance: 2.3375e-8}
    expect:
      - {metric: settle_2pct, min: 2.0, max: 2.5}   # measured 2.27 s
      - {metric: final_error, max: 0.01}            # measured 0.0026 rad
