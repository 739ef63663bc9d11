#!/usr/bin/env bash
# Real-time factor of every shipped seed diagram, plant emulators included, on one core:
# simulated seconds per wall second of `plcrt sim FILE`, best of N runs (default 3) because the
# machine may be shared. Three figures per diagram: "scans", the scan loop alone (the wall time
# `plcrt sim` prints, rounded to 1 ms by it); "process", the whole command's wall time (loading,
# compiling, LQR/fuzzy set-up, the scans); "process CPU", the same over its user + system CPU
# time, which other jobs on a loaded machine disturb least (it includes the set-up too). The
# distributed *_dds_* diagrams need partner runtimes and are measured by tools/bench_dds.sh.
# Usage: bench_seeds.sh [PLCRT] [RUNS]     (PLCRT defaults to build/tools/plcrt)
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${1:-build/tools/plcrt}
RUNS=${2:-3}
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
echo "| seed diagram | simulated [s] | scans: best wall [s] | real-time factor (scans) | all runs [s] | real-time factor (process) | real-time factor (process CPU) |"
echo "|---|---|---|---|---|---|---|"
for f in diagrams/seeds/*.yaml; do
  case "$f" in *.test.yaml | *_dds_*) continue ;; esac
  best="" all="" pbest="" cbest="" sim=""
  for _ in $(seq "$RUNS"); do
    t0=$(date +%s%N)
    # bash's `time` reports the child's user and system CPU time (getrusage, 1 ms resolution).
    cpu=$( { TIMEFORMAT='%3U %3S'; time "$PLCRT" sim "$f" > "$tmp"; } 2>&1 | awk '{print $1 + $2}')
    t1=$(date +%s%N)
    out=$(cat "$tmp")
    # "FILE: simulated 13 s (13000 scans) in 0.168 s wall"
    sim=$(sed -n 's/.*: simulated \([0-9.e+-]*\) s (.*/\1/p' <<< "$out" | head -1)
    w=$(sed -n 's/.* in \([0-9.e+-]*\) s wall.*/\1/p' <<< "$out" | head -1)
    p=$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.3f", (b - a) / 1e9}')
    all+="$w "
    if [ -z "$best" ] || awk -v a="$w" -v b="$best" 'BEGIN {exit !(a < b)}'; then best=$w; fi
    if [ -z "$pbest" ] || awk -v a="$p" -v b="$pbest" 'BEGIN {exit !(a < b)}'; then pbest=$p; fi
    if [ -z "$cbest" ] || awk -v a="$cpu" -v b="$cbest" 'BEGIN {exit !(a < b)}'; then cbest=$cpu; fi
  done
  awk -v f="$(basename "$f" .yaml)" -v d="$sim" -v b="$best" -v a="$all" -v p="$pbest" -v c="$cbest" \
    'BEGIN {printf "| %s | %g | %.3f | %.0f x | %s| %.0f x | %.0f x |\n", f, d, b, d / b, a, d / p, d / c}'
done
