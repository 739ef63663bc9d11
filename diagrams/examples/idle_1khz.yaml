# An almost idle 1 kHz diagram: a scan counter and a gain, nothing else. The scan costs well
# under a microsecond, so under `plcrt run` what is measured is the runtime's own wake-up
# latency (tools/bench_latency.sh compares it with cyclictest at the same priority).
plcrt: 1
name: idle_1khz
period: 1 ms
duration: 1 s

blocks:
  one: {type: math.constant, value: 1}
  # gain 1/period: the forward-Euler integral of 1 grows by exactly 1 per scan (a scan counter).
  count: {type: discrete.integrator, method: forward_euler, gain: 1000, in: one.y}
  twice: {type: math.gain, k: 2, in: count.y}

metrics:
  last_count: {final: count.y}
