diagram: three_axes.yaml
cases:
  - name: all three axes reach the reference
    expect:
      - {settles: x.pos, target: 0.5, band: 0.005, by: 2 s}
      - {settles: y.pos, target: 0.5, band: 0.005, by: 2 s}
      - {settles: z.pos, target: 0.5, band: 0.005, by: 2.5 s}
  - name: an instance parameter changes only its own axis
    set: {x/p.k: 0.5}
    expect:
      - {at: 0.5 s, signal: y.pos, value: 0.4, tol: 0.2}
      - {metric: y_final, min: 0.499, max: 0.501}
