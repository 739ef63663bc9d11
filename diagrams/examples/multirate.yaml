# Two rates: a 1 ms base task and a 10 ms slow task, phase-aligned. Crossing rates needs an
# explicit rate transition (rate.hold samples and holds; rate.delay delays by one slow period).
plcrt: 1
name: multirate
period: 1 ms
duration: 1 s
tasks:
  slow: 10 ms

blocks:
  wave: {type: signal.sine, amplitude: 1.0, frequency: 2 Hz}
  to_slow: {type: rate.hold, task: slow, in: wave.y}
  slow_gain: {type: math.gain, k: 0.5, task: slow, in: to_slow.y}
  to_fast: {type: rate.hold, in: slow_gain.y}
  filt: {type: discrete.filter1, tau: 20 ms, in: to_fast.y}

metrics:
  held_max: {max: to_fast.y}
  filt_rms: {rms: filt.y}
