# One axis written once as a subsystem and instantiated three times (as for the three axes of a
# delta robot). Inside a subsystem, `$name` is an input (in `in:`) or a parameter (in values).
plcrt: 1
name: three_axes
period: 1 ms
duration: 3 s

subsystems:
  axis:
    doc: P-I position loop on a first-order plant.
    inputs: [ref]
    outputs: {pos: plant.y, u: ctrl.y}
    params: {kp: 2.0, ki: 10.0, tau: ~}
    blocks:
      err: {type: math.sum, signs: "+-", in: [$ref, plant.y]}
      p: {type: math.gain, k: $kp, in: err.y}
      i: {type: discrete.integrator, gain: $ki, in: err.y}
      ctrl: {type: math.sum, signs: "++", in: [p.y, i.y]}
      plant: {type: plant.fopdt, tau: $tau, in: ctrl.y}

blocks:
  ref: {type: signal.step, time: 0.2 s, final: 0.5}
  x: {type: axis, in: {ref: ref.y}, tau: 0.2 s}
  y: {type: axis, in: {ref: ref.y}, tau: 0.3 s, kp: 3.0}
  z: {type: axis, in: {ref: ref.y}, tau: 0.4 s, ki: 8.0}

metrics:
  x_final: {final: x.pos}
  y_final: {final: y.pos}
  z_final: {final: z.pos}
  z_settle: {settling_time: z.pos, target: 0.5, band: 0.01, from: 0.2 s}
