#!/usr/bin/env bash
# The CAN stage: in Debian's own kernel booted in qemu (tools/can_vm.sh: the build machine's
# kernel may have no CAN), on vcan0 and vcan1:
#   1. the SocketCAN tests of plcrt_test_can for real (frames, filters, time stamps, floods);
#   2. the PH-LDR star over CAN in two processes: `plcrt canopen-node` runs the emulated machine
#      behind its CANopen devices, `plcrt sim` runs the seed diagram through the lockstep station
#      on the virtual clock, and candump (can-utils) records the field bus as an independent
#      observer: one SYNC per scan, the PDOs of every node, no error frames, every channel ok;
#      the metrics must equal, bit for bit, those of the same machine on the in-memory bus.
#      (A real-time `plcrt run` is not tried here: emulation without KVM cannot hold a 1 ms
#      scan; its first scan alone took 122 ms.)
# Usage: bash tools/check_can_vm.sh BUILD_DIR    (exit 77 when the VM cannot run here)
set -euo pipefail
build=$(cd "${1:?usage: check_can_vm.sh BUILD_DIR}" && pwd)
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
if [ "${PLCRT_IN_CAN_VM:-0}" != 1 ]; then
  exec bash tools/can_vm.sh --timeout 280 -- "PLCRT_IN_CAN_VM=1 bash tools/check_can_vm.sh '$build'"
fi

fail=0
echo "== SocketCAN on vcan0 (plcrt_test_can) =="
PLCRT_CAN_IFACE=vcan0 "$build/tests/plcrt_test_can" --gtest_filter='SocketCan*' --gtest_brief=1 || fail=1

echo "== PH-LDR star over CAN, two processes, lockstep on the virtual clock =="
out=$(mktemp -d)
# The reference: the same station's machine on the in-memory bus, in one process.
# 4 s of the star (its metrics are taken from 3 s on): a scan in lockstep costs about 12 ms
# under emulation, the whole 13 s would not fit the stage's three minutes.
"$build/tools/plcrt" sim diagrams/can/ph_ldr_star_mem.station.yaml -q --duration 4 --metrics-json "$out/mem.json" > /dev/null 2>&1
candump -L vcan0 > "$out/field.log" &
dump=$!
"$build/tools/plcrt" canopen-node diagrams/can/machines/ph_ldr.node.yaml --bus vcan0 --bus lab=vcan1 > "$out/node.log" 2>&1 &
node=$!
sleep 0.5
set +e
"$build/tools/plcrt" sim diagrams/can/ph_ldr_star_can_lockstep.station.yaml --duration 4 --metrics-json "$out/can.json" \
  --trace "$out/trace.csv" --signals e3d.y,robot.health > "$out/sim.log" 2>&1
rc=$?
set -e
kill -INT $node 2> /dev/null || true
wait $node 2> /dev/null || true
sleep 0.2
kill $dump 2> /dev/null || true
wait $dump 2> /dev/null || true
grep -v "^  module" "$out/sim.log" | tail -n 12
cat "$out/node.log"
if [ $rc != 0 ]; then
  echo "FAIL: plcrt sim over vcan exited $rc"
  fail=1
fi
python3 - "$out" <<'PY' || fail=1
import collections, csv, json, sys
out = sys.argv[1]
ids = collections.Counter()
err = 0
for line in open(f"{out}/field.log"):
    parts = line.split()
    if len(parts) < 3 or '#' not in parts[2]:
        continue
    cid = parts[2].split('#')[0]
    if len(cid) > 3 and int(cid, 16) & 0x20000000:
        err += 1
    ids[cid] += 1
rows = list(csv.DictReader(open(f"{out}/trace.csv")))
sync = ids.get('080', 0)
print(f"candump vcan0: {sum(ids.values())} frames, {sync} SYNC for {len(rows)} scans, RPDO 201: {ids.get('201', 0)}, "
      f"TPDOs 181/281: {ids.get('181', 0)}/{ids.get('281', 0)}, encoders 18B/18C/18D: "
      f"{ids.get('18B', 0)}/{ids.get('18C', 0)}/{ids.get('18D', 0)}, error frames {err}")
mem, can = json.load(open(f"{out}/mem.json")), json.load(open(f"{out}/can.json"))
for k in mem:
    print(f"  {k}: in-memory bus {mem[k]!r}, vcan {can.get(k)!r}")
ok = True
if any(v is None for v in mem.values()):
    print("FAIL: a metric without a value"); ok = False
if mem != can:
    print("FAIL: the run over vcan differs from the run over the in-memory bus"); ok = False
if sync != len(rows) + 2:  # one SYNC per scan, the first exchange's and the last safe write's
    print(f"FAIL: {sync} SYNCs for {len(rows)} scans"); ok = False
if min(ids.get(c, 0) for c in ('201', '181', '281', '18B', '18C', '18D')) < len(rows):
    print("FAIL: a PDO is missing from the bus"); ok = False
if err:
    print("FAIL: error frames on the bus"); ok = False
bad = sum(1 for r in rows if float(r['robot.health[0]']) != 0)
if bad:
    print(f"FAIL: {bad} scans with a channel not ok"); ok = False
sys.exit(0 if ok else 1)
PY
rm -rf "$out"
exit $fail
