# Seeded Gaussian noise through a first- and a second-order low-pass: same seed, same numbers,
# on every machine and every rerun.
plcrt: 1
name: noise_filter
period: 1 ms
duration: 2 s

blocks:
  noise: {type: signal.noise, mean: 0, stddev: 1.0, seed: 42}
  lp1: {type: discrete.filter1, tau: 50 ms, in: noise.y}
  lp2: {type: discrete.filter2, wn: 60 rad/s, zeta: 0.7, in: noise.y}

metrics:
  noise_rms: {rms: noise.y}
  lp1_rms: {rms: lp1.y}
  lp2_rms: {rms: lp2.y}
