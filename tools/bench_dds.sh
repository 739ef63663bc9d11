#!/usr/bin/env bash
# Command round trip of a running station over DDS against ddsperf's ping-pong (Debian
# cyclonedds-tools), one after the other in one invocation so that both see the same machine:
#   1. `plcrt run` on diagrams/stations/pid_dds_bench.station.yaml (pid_dds with a rate limit no
#      benchmark reaches), then `plcrt set --repeat N --json pid.kp=1.5` against it: N commands
#      one after another, each waiting for its reply, after one warm-up command;
#   2. ddsperf pong + ddsperf ping (as fast as the pongs come back), reliable, small samples,
#      once with listeners (ddsperf's default: the reply is written from Cyclone's receive
#      thread) and once with waitsets (a thread woken per sample on both sides).
# Prints p50 and p99 of each round trip and the ratio plcrt / ddsperf (goal: <= 1.5).
#   tools/bench_dds.sh [--count N] [--seconds S] [--plcrt PATH] [--domain D]
# Defaults: 2000 commands, 5 s per ddsperf mode, ./build/tools/plcrt, a domain id from this
# shell's pid (201..232, beside the tests' 1..200). Loopback only (CYCLONEDDS_URI below).
set -euo pipefail
cd "$(dirname "$0")/.."
COUNT=2000
DDSPERF_SECONDS=5
PLCRT=./build/tools/plcrt
DOMAIN=$((201 + $$ % 32))
while [ $# -gt 0 ]; do
  case "$1" in
    --count) COUNT=${2:?}; shift 2 ;;
    --seconds) DDSPERF_SECONDS=${2:?}; shift 2 ;;
    --plcrt) PLCRT=${2:?}; shift 2 ;;
    --domain) DOMAIN=${2:?}; shift 2 ;;
    *) echo "bench_dds: unknown argument '$1'; expected --count N, --seconds S, --plcrt PATH or --domain D" >&2; exit 2 ;;
  esac
done
case "$COUNT" in ''|*[!0-9]*) echo "bench_dds: --count: expected a whole number, found '$COUNT'" >&2; exit 2 ;; esac
case "$DDSPERF_SECONDS" in ''|*[!0-9]*|0) echo "bench_dds: --seconds: expected a whole number of seconds >= 2, found '$DDSPERF_SECONDS'" >&2; exit 2 ;; esac
# ddsperf's first report covers discovery and is dropped (as plcrt's warm-up command): at
# least one more is needed.
[ "$DDSPERF_SECONDS" -ge 2 ] || { echo "bench_dds: --seconds: at least 2 (the first second is discovery)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "bench_dds: ddsperf not found; install Debian's cyclonedds-tools" >&2; exit 2; }
[ -x "$PLCRT" ] || { echo "bench_dds: $PLCRT is not an executable; build first or pass --plcrt PATH" >&2; exit 2; }

# The tests' loopback configuration (tests/dds/dds_cli_test.cpp): no multicast, the peer is
# 127.0.0.1, so neither run depends on (or disturbs) a network.
export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>100</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'

tmp=$(mktemp -d)
pids=()
cleanup() {
  # Every child this script started, by its pid; then their files.
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

load_before=$(uptime | sed 's/.*load average: //')

# 1. plcrt. The station file names domain 0 and a diagram relative to itself: a copy with the
# private domain and the diagram's absolute path.
STATION=pid_dds_bench
sed -e "s|^diagram: \.\./|diagram: $PWD/diagrams/|" -e "s|^  domain: .*|  domain: $DOMAIN|" \
  diagrams/stations/$STATION.station.yaml >"$tmp/$STATION.station.yaml"
"$PLCRT" run "$tmp/$STATION.station.yaml" --duration "3600 s" >"$tmp/run.out" 2>"$tmp/run.err" &
run_pid=$!
pids+=("$run_pid")
for _ in $(seq 300); do
  grep -q ": running" "$tmp/run.err" 2>/dev/null && break
  kill -0 "$run_pid" 2>/dev/null || { cat "$tmp/run.err" >&2; echo "bench_dds: plcrt run ended before it ran" >&2; exit 1; }
  sleep 0.1
done
grep -q ": running" "$tmp/run.err" || { cat "$tmp/run.err" >&2; echo "bench_dds: plcrt run did not start within 30 s" >&2; exit 1; }
set +e
"$PLCRT" set --repeat "$COUNT" --json --domain "$DOMAIN" --station "$STATION" --timeout "10 s" pid.kp=1.5 \
  >"$tmp/set.json" 2>"$tmp/set.err"
set_rc=$?
set -e
kill "$run_pid" 2>/dev/null || true
wait "$run_pid" 2>/dev/null || true
if [ ! -s "$tmp/set.json" ]; then
  cat "$tmp/set.err" >&2
  echo "bench_dds: plcrt set --repeat printed no summary (exit code $set_rc)" >&2
  exit 1
fi

# 2. ddsperf. Ping and pong are always reliable and keep-last 1 (ddsperf -h); plcrt's command
# and reply topics are reliable, keep-last 64, which only matters when samples queue up, and one
# command is in flight at a time. 100 bytes: about what plcrt's command and reply serialize to
# (the station, the client's user@host:pid, the target and value; the reason on the way back).
# The pong runs a little longer than the ping, so that the ping's last second has its pongs.
ddsperf_run() {
  local mode=$1
  ddsperf -i "$DOMAIN" -D $((DDSPERF_SECONDS + 2)) pong "$mode" >"$tmp/pong_$mode.out" 2>&1 &
  local pong_pid=$!
  pids+=("$pong_pid")
  ddsperf -i "$DOMAIN" -D "$DDSPERF_SECONDS" ping size 100 "$mode" >"$tmp/ping_$mode.out" 2>&1 ||
    { cat "$tmp/ping_$mode.out" >&2; echo "bench_dds: ddsperf ping ($mode) failed" >&2; exit 1; }
  kill "$pong_pid" 2>/dev/null || true
  wait "$pong_pid" 2>/dev/null || true
}
ddsperf_run listener
ddsperf_run waitset

load_after=$(uptime | sed 's/.*load average: //')
echo "bench_dds: loopback, domain $DOMAIN; $COUNT plcrt commands after 1 warm-up; ddsperf $DDSPERF_SECONDS s per mode (first second dropped)"
echo "bench_dds: $(uname -r), $(nproc) CPUs, load average before $load_before, after $load_after"
python3 - "$tmp/set.json" "$tmp/ping_listener.out" "$tmp/ping_waitset.out" <<'PY'
import json, re, statistics, sys

s = None
for line in open(sys.argv[1]):
    line = line.strip()
    if line.startswith("{"):
        s = json.loads(line)
if s is None or "p50_us" not in s:
    sys.exit("bench_dds: no JSON summary from plcrt set --repeat")

# ddsperf ping, one line a second and peer (ddsperf.c, print_stats):
#   "[pid] T  host:pid size S mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N"
# The figures are half the round trip: ddsperf records (now - the ping's timestamp) / 2
# (process_pong -> update_roundtrip), a one-way estimate; they are doubled here to compare
# round trip with round trip. Percentiles of separate seconds do not combine exactly: the
# median over the seconds (the first dropped: discovery) is taken.
pat = re.compile(r"size \d+ mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")
def ddsperf(path):
    rows = [m.groups() for m in map(pat.search, open(path)) if m]
    rows = rows[1:]
    if not rows:
        sys.exit("bench_dds: no ddsperf ping statistics in " + path + " after its first second")
    p50 = 2 * statistics.median(float(r[2]) for r in rows)
    p99 = 2 * statistics.median(float(r[4]) for r in rows)
    return p50, p99, sum(int(r[6]) for r in rows)

lp50, lp99, ln = ddsperf(sys.argv[2])
wp50, wp99, wn = ddsperf(sys.argv[3])
print(f"{'round trip':44}{'p50 [us]':>10}{'p99 [us]':>10}{'samples':>10}")
print(f"{'plcrt set -> plcrt run -> reply':44}{s['p50_us']:>10.1f}{s['p99_us']:>10.1f}{s['n']:>10}")
print(f"{'ddsperf ping-pong, listener (2 x reported)':44}{lp50:>10.1f}{lp99:>10.1f}{ln:>10}")
print(f"{'ddsperf ping-pong, waitset (2 x reported)':44}{wp50:>10.1f}{wp99:>10.1f}{wn:>10}")
r50, r99 = s["p50_us"] / lp50, s["p99_us"] / lp99
print(f"{'ratio plcrt / ddsperf listener':44}{r50:>10.2f}{r99:>10.2f}")
print(f"{'ratio plcrt / ddsperf waitset':44}{s['p50_us'] / wp50:>10.2f}{s['p99_us'] / wp99:>10.2f}")
print("goal (ratio to ddsperf listener <= 1.5 at p50 and p99): " + ("met" if r50 <= 1.5 and r99 <= 1.5 else "missed"))
if s.get("refused", 0):
    print(f"note: {s['refused']} of {s['n']} commands were refused (see plcrt set's reason); those took a shorter path")
print("""what each measures:
  plcrt: client write -> the runtime's Cyclone receive thread raises SIGRTMIN+1 -> the service
         thread leaves sigtimedwait, takes the command, admits, validates and stages it (the PID
         rebuilt with the new gain for the next scan boundary), writes the audit line, replies
         -> the client's waitset wakes its main thread, which takes the reply.
  ddsperf listener: the pong writes its reply from the receive thread's listener, the ping its
         next ping from its own: no thread hand-over, nothing done with the sample.
  ddsperf waitset: both sides wake a waiting thread per sample, as plcrt's client and service
         thread are woken, still with nothing done with the sample.""")
PY
