#!/usr/bin/env bash
# The traces of every shipped diagram stay byte-identical across refactors of the runtime:
# `plcrt sim` of each diagram (trace of every signal, metrics JSON, exit code) hashed and
# compared with tests/data/traces/sha256.txt. A change of numbers that is a deliberate fix is
# re-recorded with --record and said so in its commit.
# Usage: check_traces.sh PLCRT SRC_DIR [--record]
set -euo pipefail
PLCRT=$(realpath "$1")
SRC=$(realpath "$2")
MODE=${3:-check}
EXPECTED="$SRC/tests/data/traces/sha256.txt"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$SRC"
got="$work/got.txt"
: > "$got"
# Diagrams only: test files, subsystem fragments and data folders are not run on their own.
while IFS= read -r f; do
  if grep -qE '^(inputs|outputs):' "$f"; then continue; fi
  # A distributed diagram (dds.subscribe) needs its partner runtimes: tests/dds/distributed_test.cpp
  # runs those together, against the single-process diagram whose trace is recorded here.
  if grep -q 'type: dds\.subscribe' "$f"; then continue; fi
  rc=0
  "$PLCRT" sim "$f" -q --trace "$work/t.csv" --metrics-json "$work/m.json" > "$work/out.txt" 2>&1 || rc=$?
  th=$( [ -f "$work/t.csv" ] && sha256sum < "$work/t.csv" | cut -c1-16 || echo none)
  mh=$( [ -f "$work/m.json" ] && sha256sum < "$work/m.json" | cut -c1-16 || echo none)
  echo "$f rc=$rc trace=$th metrics=$mh" >> "$got"
  rm -f "$work/t.csv" "$work/m.json"
done < <(find diagrams -name '*.yaml' ! -name '*.test.yaml' ! -name '*.station.yaml' | grep -vE '/(tables|rules|data|fuzzy|machines)/' | LC_ALL=C sort)
if [ "$MODE" = "--record" ]; then
  cp "$got" "$EXPECTED"
  echo "recorded $(wc -l < "$got") diagrams into $EXPECTED"
  exit 0
fi
if ! diff -u "$EXPECTED" "$got"; then
  echo "traces differ from tests/data/traces/sha256.txt (lines with - are expected, + are this build)"
  exit 1
fi
echo "traces: $(wc -l < "$got") diagrams byte-identical"
