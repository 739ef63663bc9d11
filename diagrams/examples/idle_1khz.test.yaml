# The idle benchmark diagram counts scans: scan k (from 0) outputs k, and the gain doubles it.
diagram: idle_1khz.yaml
cases:
  - name: one count per scan, doubled by the gain
    expect:
      - {at: 0 s, signal: count.y, value: 0, tol: 0}
      - {at: 500 ms, signal: count.y, value: 500, tol: 1e-9}
      - {at: 500 ms, signal: twice.y, value: 1000, tol: 1e-9}
      - {metric: last_count, min: 999, max: 999}
