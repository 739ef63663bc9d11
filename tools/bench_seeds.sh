#!/usr/bin/env bash
# Real-time factor of every shipped seed diagram, plant emulators included, on one core:
# simulated seconds per wall second of `plcrt sim FILE`, best of N runs (default 3) because the
# machine may be shared. Two figures per diagram: "scans", the scan loop alone (the wall time
# `plcrt sim` prints, rounded to 1 ms by it), and "process", the whole command (loading,
# compiling, LQR/fuzzy set-up, the scans). The distributed *_dds_* diagrams need partner
# runtimes and are measured by tools/bench_dds.sh instead.
# Usage: bench_seeds.sh [PLCRT] [RUNS]     (PLCRT defaults to build/tools/plcrt)
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${1:-build/tools/plcrt}
RUNS=${2:-3}
echo "| seed diagram | simulated [s] | scans: best wall [s] | real-time factor (scans) | all runs [s] | real-time factor (process) |"
echo "|---|---|---|---|---|---|"
for f in diagrams/seeds/*.yaml; do
  case "$f" in *.test.yaml | *_dds_*) continue ;; esac
  best="" all="" pbest="" sim=""
  for _ in $(seq "$RUNS"); do
    t0=$(date +%s%N)
    out=$("$PLCRT" sim "$f")
    t1=$(date +%s%N)
    # "FILE: simulated 13 s (13000 scans) in 0.168 s wall"
    sim=$(sed -n 's/.*: simulated \([0-9.e+-]*\) s (.*/\1/p' <<< "$out" | head -1)
    w=$(sed -n 's/.* in \([0-9.e+-]*\) s wall.*/\1/p' <<< "$out" | head -1)
    p=$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.3f", (b - a) / 1e9}')
    all+="$w "
    if [ -z "$best" ] || awk -v a="$w" -v b="$best" 'BEGIN {exit !(a < b)}'; then best=$w; fi
    if [ -z "$pbest" ] || awk -v a="$p" -v b="$pbest" 'BEGIN {exit !(a < b)}'; then pbest=$p; fi
  done
  awk -v f="$(basename "$f" .yaml)" -v d="$sim" -v b="$best" -v a="$all" -v p="$pbest" \
    'BEGIN {printf "| %s | %g | %.3f | %.0f x | %s| %.0f x |\n", f, d, b, d / b, a, d / p}'
done
