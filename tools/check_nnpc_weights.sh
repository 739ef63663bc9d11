#!/usr/bin/env bash
# Reruns tools/train_nnpc.sh into a scratch directory and checks that it reproduces the NNPC
# weights committed under diagrams/seeds/data/ (so the shipped networks are what the script
# makes, not hand-edited). Numbers are compared to 1e-6 relative: the LM training is
# deterministic on one machine, but 300 epochs amplify the last bits of a different CPU's libm
# and BLAS kernels (measured: the commit that shipped these weights, rebuilt on another 2-core
# machine, retrains them up to 4.8e-8 off); a hand edit or a changed training is far larger.
# Usage: check_nnpc_weights.sh PLCRT SRC_DIR
set -euo pipefail
PLCRT=$(realpath "$1")
SRC=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$SRC"
PLCRT="$PLCRT" PLCRT_NNPC_WORK="$work/data" bash tools/train_nnpc.sh "$work/nets" > "$work/log" 2>&1 \
  || { cat "$work/log"; echo "train_nnpc.sh failed"; exit 1; }
/usr/bin/python3 - "$SRC/diagrams/seeds/data" "$work/nets" <<'PY'
import re, sys
num = re.compile(r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")
bad = 0
for i in (1, 2, 3):
    a = [l for l in open(f"{sys.argv[1]}/nnpc_axis{i}.yaml") if not l.startswith("#")]
    b = [l for l in open(f"{sys.argv[2]}/nnpc_axis{i}.yaml") if not l.startswith("#")]
    if len(a) != len(b):
        print(f"nnpc_axis{i}.yaml: {len(a)} lines committed, {len(b)} retrained"); bad += 1; continue
    for k, (x, y) in enumerate(zip(a, b)):
        nx, ny = num.findall(x), num.findall(y)
        if num.sub("#", x) != num.sub("#", y) or len(nx) != len(ny) or any(
                abs(float(u) - float(v)) > 1e-6 * max(1.0, abs(float(u))) for u, v in zip(nx, ny)):
            print(f"nnpc_axis{i}.yaml line {k + 1}: committed {x.strip()!r}, retrained {y.strip()!r}"); bad += 1; break
sys.exit(1 if bad else 0)
PY
echo "NNPC weights: tools/train_nnpc.sh reproduces diagrams/seeds/data/nnpc_axis{1,2,3}.yaml"
