#!/usr/bin/env bash
# How far a whole closed-loop seed run moves when only the plant's step changes: the diagram is
# simulated once with MODULE.substeps=REF and once per candidate N, and the traced signals and the
# metrics are compared. Prints one Markdown row per N: the largest deviation of each signal over
# the run, the largest change of a metric, and the wall time. For a loop that is sensitive to its
# last digits (the PH-LDR: 1 um encoder, stick/slip) this measures that sensitivity rather than the
# integration error, which tests/plants/integration_error_test.cpp measures one period at a time
# (docs/plants.md "Integration").
# Usage: integration_error.sh DIAGRAM MODULE SIGNALS "N1 N2 ..." [REF]
#   e.g. integration_error.sh diagrams/seeds/ph_ldr_star.yaml robot robot.true_q,robot.true_p "1 2 5"
# Environment: PLCRT (default build/tools/plcrt); extra `plcrt sim` options in SIM_ARGS.
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${PLCRT:-build/tools/plcrt}
diagram=$1 module=$2 signals=$3 candidates=$4 ref=${5:-500}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # $1 substeps, $2 output stem
  local t0 t1
  t0=$(date +%s%N)
  # shellcheck disable=SC2086
  "$PLCRT" sim "$diagram" -q --set "$module.substeps=$1" --signals "$signals" --trace "$2.csv" \
    --metrics-json "$2.json" ${SIM_ARGS:-}
  t1=$(date +%s%N)
  echo $(((t1 - t0) / 1000000)) > "$2.ms"
}
run "$ref" "$work/ref"
echo "reference: $module.substeps=$ref ($(cat "$work/ref.ms") ms wall)"
for n in $candidates; do
  run "$n" "$work/n$n"
  python3 - "$work/ref" "$work/n$n" "$n" <<'EOF'
import csv, json, sys
ref, got, n = sys.argv[1], sys.argv[2], sys.argv[3]
a = list(csv.reader(open(ref + ".csv")))
b = list(csv.reader(open(got + ".csv")))
head = a[0]
dev = [0.0] * len(head)
for ra, rb in zip(a[1:], b[1:]):
    for i in range(1, len(head)):
        dev[i] = max(dev[i], abs(float(ra[i]) - float(rb[i])))
ma, mb = json.load(open(ref + ".json")), json.load(open(got + ".json"))
metric = max(((abs(mb[k] - ma[k]), k) for k in ma if ma[k] is not None and mb[k] is not None), default=(0.0, "-"))
cols = ", ".join("%s %.3g" % (head[i], dev[i]) for i in range(1, len(head)))
print("| substeps %s | %s | largest metric change %.3g (%s) | %s ms |" % (n, cols, metric[0], metric[1], open(got + ".ms").read().strip()))
EOF
done
