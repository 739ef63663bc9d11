#!/usr/bin/env bash
# shellcheck disable=SC2086  # the variant strings are split into --set arguments on purpose
# Ablation of the flow-inverting pressure control on the valve-driven platform
# (parallel_platform_cciarc_flowinv.yaml) against the PI pressure loop of
# parallel_platform_cciarc_valves.yaml, all with --set overrides, at braid friction (the
# emulator's hysteresis) 0, 5 % and 10 %. Prints the Markdown table of
# docs/seeds/parallel_platform.md ("Ablation", eM roll / pitch in deg over the last two periods,
# 30-50 s, on the emulator's true_pose) and the single figures after it.
# Usage: tools/ablation_platform_valves.sh [extra --set args...]   (passed to every run, e.g.
#   --set plant.integrator=rk4 --set plant.substeps=5)
#   PLCRT=path/to/plcrt (default build/tools/plcrt)
set -euo pipefail
set -f   # the --set values hold brackets
cd "$(dirname "$0")/.."
PLCRT=${PLCRT:-build/tools/plcrt}
FLOWINV=diagrams/seeds/parallel_platform_cciarc_flowinv.yaml
PI=diagrams/seeds/parallel_platform_cciarc_valves.yaml
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# the outer (ARC and cross-coupling) gains of parallel_platform_cciarc_valves.yaml: ks 200, h 10, eta 5
old_gains="--set arc1.ks=200 --set arc2.ks=200 --set arc3.ks=200"
old_gains+=" --set arc1.h=10 --set arc2.h=10 --set arc3.h=10 --set cc.eta=5"
# the lowered outer gains of parallel_platform_cciarc_flowinv.yaml: ks 100, h 6, eta 2
new_gains="--set arc1.ks=100 --set arc2.ks=100 --set arc3.ks=100"
new_gains+=" --set arc1.h=6 --set arc2.h=6 --set arc3.h=6 --set cc.eta=2"
fixed_ch="--set ch_hat.gain=0"                         # c_h held at the assumed 5 % (5e-4 m^2)
no_ch="--set ch_hat.gain=0 --set ch_hat.initial=0"     # no braid friction in the force inversion
no_lead="--set pc_d.k=0"                               # kd_p = 0
no_ff="--set ff_rate.k=0"                              # no dp_d/dt feedforward
no_vol="--set m_vg.k=0"                                # no p V'(L) L' term in the mass flow
no_int="--set pc_i.gain=0"                             # ki_p = 0
multisine="--set ref/mode.value=[1]"

# run DIAGRAM HYSTERESIS [SETS...]: prints "eM_roll eM_pitch" in deg ("- -" if the run fails)
run() {
  local diagram=$1 hyst=$2
  shift 2
  rm -f "$TMP/m.json"
  if "$PLCRT" sim "$diagram" --set plant.hysteresis="$hyst" "$@" "${extra[@]}" \
       --metrics-json "$TMP/m.json" -q >"$TMP/log" 2>&1; then
    python3 - "$TMP/m.json" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))
def f(x):
    x = math.degrees(x)
    return "nan" if not math.isfinite(x) else f"{x:#.3g}".rstrip(".")  # 3 figures: 1.10, 0.830
print(f(m["eM_roll"]), f(m["eM_pitch"]))
PY
  else
    echo "- -"
  fi
}
extra=("$@")

# "the flow inversion alone": the chamber and valve inversion with its P + I and the dp_d/dt
# feedforward, neither the lead nor the braid friction compensation. The lowered outer gains over
# the PI sit at the edge of stability: their figures jump with a 1e-4 relative change of a
# gain (at 5 %, RK4 at 5 substeps: 0.86 / 2.4 deg at eta 2, 2.9 / 6.0 deg at eta 1.999).
variants=(
  "the diagram|$FLOWINV|"
  "braid friction fixed at 5 % (not adapted)|$FLOWINV|$fixed_ch"
  "no braid friction compensation|$FLOWINV|$no_ch"
  "no braid friction compensation, no lead|$FLOWINV|$no_ch $no_lead"
  "the flow inversion alone, with the old outer gains|$FLOWINV|$no_ch $no_lead $old_gains"
  "the diagram with the old outer gains|$FLOWINV|$old_gains"
  "the lowered outer gains over the PI pressure loop|$PI|$new_gains"
  "without the lead (kd = 0)|$FLOWINV|$no_lead"
)

echo "| variant | 0 | 5 % | 10 % |"
echo "|---|---|---|---|"
for v in "${variants[@]}"; do
  IFS='|' read -r name diagram sets <<<"$v"
  row="| $name |"
  for h in 0 0.05 0.1; do
    read -r r p < <(run "$diagram" "$h" $sets)
    row+=" $r / $p |"
  done
  echo "$row"
done
echo
echo "(eM roll / pitch [deg] at braid friction 0 | 5 % | 10 %.)"
echo
read -r r _ < <(run "$FLOWINV" 0.05 $no_ff)
echo "- without the dp_d/dt feedforward (ff_rate.k=0), 5 %: eM roll $r deg"
read -r _ p < <(run "$FLOWINV" 0 $no_vol)
echo "- without the volume term (m_vg.k=0), 0: eM pitch $p deg"
read -r r p < <(run "$FLOWINV" 0 $no_int)
echo "- without the integral (pc_i.gain=0), 0: eM roll / pitch $r / $p deg"
read -r r _ < <(run "$FLOWINV" 0.05 $multisine)
read -r rpi _ < <(run "$PI" 0.05 $multisine)
echo "- multi-sine reference (ref/mode.value=[1]), 5 %: eM roll $r deg (the PI: $rpi deg)"
