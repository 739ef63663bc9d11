#!/usr/bin/env bash
# Ablation of seed 003 Fig. 6 on the emulated parallel platform: CCIARC against the integral-free
# CCARC, the coupling-free IARC, ARC (neither) and PD, all from one diagram with --set overrides.
# Prints a Markdown table of the eq (42) indices over the last two periods (30-50 s), computed on
# the emulator's true_pose (deg and mm). Usage: tools/ablation_platform.sh [extra --set args...]
#   PLCRT=path/to/plcrt (default build/tools/plcrt)
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${PLCRT:-build/tools/plcrt}
DIAGRAM=diagrams/seeds/parallel_platform_cciarc.yaml
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

no_ki="--set arc1.ki=0 --set arc2.ki=0 --set arc3.ki=0"   # integral feedback off (the "I")
no_cc="--set cc.eta=0"                                     # coupling factor 0: E = e (no eq 12)
variants=(
  "CCIARC|"
  "CCARC (integral-free)|$no_ki"
  "IARC (coupling-free)|$no_cc"
  "ARC|$no_ki $no_cc"
  "PD|--set pd_mode.value=[1]"
)

echo "| variant | eM roll [deg] | eM pitch [deg] | eM z [mm] | em roll [deg] | em pitch [deg] | em z [mm] |"
echo "|---|---|---|---|---|---|---|"
i=0
for v in "${variants[@]}"; do
  name=${v%%|*}
  sets=${v#*|}
  # shellcheck disable=SC2086
  "$PLCRT" sim "$DIAGRAM" $sets "$@" --metrics-json "$TMP/$i.json" -q
  python3 - "$TMP/$i.json" "$name" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))
d, mm = math.degrees, lambda x: 1e3 * x
print(f"| {sys.argv[2]} | {d(m['eM_roll']):.4f} | {d(m['eM_pitch']):.4f} | {mm(m['eM_z']):.3f} | "
      f"{d(m['em_roll']):.5f} | {d(m['em_pitch']):.5f} | {mm(m['em_z']):.4f} |")
PY
  i=$((i + 1))
done
echo "| paper CCIARC (pseudo-random signal, Fig. 8) | 0.2412 | 0.1703 | 0.572 | 0.0316 | 0.0275 | 0.1564 |"
