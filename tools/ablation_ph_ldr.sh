#!/usr/bin/env bash
# Ablation of the PH-LDR controller of seed 000 (README table): PID alone, fuzzy-PID alone,
# fuzzy-PID + the linear pre-compensation of eq (31), fuzzy-PID + NNPC (the paper's controller),
# each at 24 and 28 degC on the star (§5.1) and the helix (§5.2), on the emulator's defaults, and
# the full controller with a smoother seal friction (30 N / 25 N, 50 N s/m: what the friction
# decides; no seed diagram runs on it). Prints a Markdown table of the metrics in mm.
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${PLCRT:-./build/tools/plcrt}
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
no_fuzzy=""
for a in 1 2 3; do no_fuzzy+="--set ax$a/gains.dkp_max=0 --set ax$a/gains.dki_max=0 --set ax$a/gains.dkd_max=0 "; done
row() {  # $1 label, $2 trajectory, $3 temperature, rest: --set options
  local label=$1 traj=$2 temp=$3
  shift 3
  # shellcheck disable=SC2068
  "$PLCRT" sim "diagrams/seeds/ph_ldr_$traj.yaml" -q --set "robot.temperature=$temp degC" $@ --metrics-json "$tmp"
  awk -v l="$label" -v tr="$traj" -v T="$temp" -F'[:,]' '
    /"e3d_max"/ {e=$2} /"e1_max"/ {a=$2} /"e2_max"/ {b=$2} /"e3_max"/ {c=$2} /"e3d_rms"/ {r=$2}
    END {printf "| %s | %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n", l, tr, T, e*1000, a*1000, b*1000, c*1000, r*1000}' "$tmp"
}
echo "| controller | trajectory | degC | e3D max | e1 max | e2 max | e3 max | e3D rms |"
echo "|---|---|---|---|---|---|---|---|"
for traj in star helix; do
  for T in 24 28; do
    row "PID alone" "$traj" "$T" --set precomp.value=0 $no_fuzzy
    row "fuzzy-PID alone" "$traj" "$T" --set precomp.value=0
    row "fuzzy-PID + linear PC (eq 31)" "$traj" "$T" --set precomp.value=1
    row "**fuzzy-PID + NNPC**" "$traj" "$T" --set precomp.value=2
  done
  row "fuzzy-PID + NNPC, smoother friction (30 N / 25 N / 50 N s/m)" "$traj" 24 --set precomp.value=2 \
    --set robot.static_friction=30 --set robot.coulomb_friction=25 --set robot.viscous_friction=50
done
