diagram: multirate.yaml
cases:
  - name: the slow task samples and holds every 10 ms
    expect:
      # The sine is sampled at t = 0, 10 ms, ...; between samples the held value is constant.
      - {at: 5 ms, signal: to_fast.y, value: 0.0, tol: 1e-12}
      - {at: 15 ms, signal: to_fast.y, value: 0.06266661678215213, tol: 1e-12}
      - {always: to_fast.y, min: -0.5, max: 0.5}
