#!/usr/bin/env bash
# Wake-up latency of `plcrt run` against cyclictest (Debian rt-tests), same priority, same
# period (1 ms), same memory locking, one after the other in one invocation so that both see the
# same machine. Prints p99 and max of each and the ratio plcrt / cyclictest (goal: <= 1.2).
#   tools/bench_latency.sh [--seconds S] [--priority N] [--plcrt PATH]
# Defaults: 30 s each, priority 80, ./build/tools/plcrt. Where SCHED_FIFO is refused both run
# under normal scheduling, and the output says so.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=30
PRIO=80
PLCRT=./build/tools/plcrt
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_EACH=${2:?}; shift 2 ;;
    --priority) PRIO=${2:?}; shift 2 ;;
    --plcrt) PLCRT=${2:?}; shift 2 ;;
    *) echo "bench_latency: unknown argument '$1'; expected --seconds S, --priority N or --plcrt PATH" >&2; exit 2 ;;
  esac
done
DIAGRAM=diagrams/examples/idle_1khz.yaml
# The duration as `plcrt run --duration` takes it, in one place.
RUN_DURATION=(--duration "$SECONDS_EACH")
command -v cyclictest >/dev/null || { echo "bench_latency: cyclictest not found; install Debian's rt-tests (tools/setup.sh)" >&2; exit 2; }
[ -x "$PLCRT" ] || { echo "bench_latency: $PLCRT is not an executable; build first or pass --plcrt PATH" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if chrt -f "$PRIO" true 2>/dev/null; then
  mode="SCHED_FIFO priority $PRIO"
  CT_PRIO=(-p "$PRIO"); RUN_PRIO=(--priority "$PRIO")
else
  mode="normal scheduling (SCHED_FIFO $PRIO refused here: run as root or with LimitRTPRIO)"
  CT_PRIO=(); RUN_PRIO=()
fi
echo "bench_latency: $SECONDS_EACH s each at 1 kHz, memory locked, $mode; $(uname -r), $(nproc) CPUs"

# cyclictest: one thread, 1000 us interval on absolute deadlines (clock_nanosleep TIMER_ABSTIME,
# its default), mlockall, a 1 us histogram up to 100 ms written to a file.
cyclictest -q -m -t1 "${CT_PRIO[@]}" -i 1000 -D "$SECONDS_EACH" -h 100000 --histfile="$tmp/ct_hist.txt" >"$tmp/ct.out" 2>&1 ||
  { cat "$tmp/ct.out" >&2; echo "bench_latency: cyclictest failed" >&2; exit 1; }

set +e
"$PLCRT" run "$DIAGRAM" "${RUN_DURATION[@]}" "${RUN_PRIO[@]}" --lock-memory --stats-json "$tmp/plcrt.json" \
  >"$tmp/run.out" 2>"$tmp/run.err"
rc=$?
set -e
if [ ! -s "$tmp/plcrt.json" ]; then
  cat "$tmp/run.err" >&2
  echo "bench_latency: plcrt run wrote no --stats-json file (exit code $rc); this benchmark needs a plcrt whose run command writes latency_ns {min,p50,p99,p999,max,mean}" >&2
  exit 1
fi

python3 - "$tmp/ct_hist.txt" "$tmp/plcrt.json" <<'PY'
import json, sys

# cyclictest --histfile: lines "<us> <count>" per bucket, then "# Total:", "# Max Latencies:"
# and "# Histogram Overflows:" comment lines (rt-tests src/cyclictest/cyclictest.c, print_hist).
counts, overflow, ct_max = {}, 0, None
for line in open(sys.argv[1]):
    f = line.split()
    if not f:
        continue
    if line.startswith("# Max Latencies:"):
        ct_max = int(f[3])
    elif line.startswith("# Histogram Overflows:"):
        overflow = int(f[3])
    elif not line.startswith("#"):
        counts[int(f[0])] = int(f[1])
total = sum(counts.values()) + overflow
if total == 0 or ct_max is None:
    sys.exit("bench_latency: cyclictest wrote no histogram")
# p99: the smallest latency with at least 99 % of the samples at or below it (1 us buckets).
need, acc, ct_p99 = 0.99 * total, 0, None
for us in sorted(counts):
    acc += counts[us]
    if acc >= need:
        ct_p99 = us
        break
if ct_p99 is None:
    sys.exit("bench_latency: cyclictest's p99 lies beyond its 100 ms histogram")

stats = json.load(open(sys.argv[2]))
lat = stats.get("latency_ns")
if not isinstance(lat, dict) or "p99" not in lat or "max" not in lat:
    sys.exit("bench_latency: " + sys.argv[2] + " has no latency_ns {p99, max}; this plcrt's run --stats-json "
             "does not report wake-up latency yet (keys found: " + ", ".join(sorted(stats)) + ")")
pl_p99, pl_max = lat["p99"] / 1000.0, lat["max"] / 1000.0
print(f"{'':24}{'p99 [us]':>10}{'max [us]':>10}{'samples':>10}")
print(f"{'cyclictest':24}{ct_p99:>10.1f}{ct_max:>10.1f}{total:>10}")
print(f"{'plcrt run':24}{pl_p99:>10.1f}{pl_max:>10.1f}{stats.get('scans', '?'):>10}")
r99 = pl_p99 / max(ct_p99, 1)
rmax = pl_max / max(ct_max, 1)
print(f"{'ratio plcrt/cyclictest':24}{r99:>10.2f}{rmax:>10.2f}")
print("goal (ratio <= 1.2): " + ("met" if r99 <= 1.2 and rmax <= 1.2 else "missed"))
PY
