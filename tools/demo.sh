#!/usr/bin/env bash
# Sets up, builds, and runs the main demonstration (README, first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)
cmake -S . -B build "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${PLCRT_JOBS:-2}" --target plcrt
mkdir -p out
P=./build/tools/plcrt
if [ -n "${PLCRT_DEMO:-}" ]; then  # any other diagram: check, simulate, plot every traced signal
  "$P" check "$PLCRT_DEMO"
  "$P" sim "$PLCRT_DEMO" --trace out/demo.csv --metrics-json out/demo_metrics.json --plot out/demo.png
  "$P" graph "$PLCRT_DEMO" -o out/demo.svg
  echo "demo: trace out/demo.csv, metrics out/demo_metrics.json, plot out/demo.png, diagram out/demo.svg"
  exit 0
fi
# The main demonstration: the PH-LDR of seed 000 on the star loop of §5.1, against the emulated
# robot at its defaults (the rig's 700 l/min valve on the device model, energy chambers, the
# module's friction), with the controller that meets the paper there: a force-state LQR per axis
# with a valve dither (ph_ldr_star_lqr.yaml; the paper's own fuzzy-PID + NNPC is ph_ldr_star.yaml).
# Check, run, plot (Figs 10-13 of the paper), its diagram tests.
STAR=diagrams/seeds/ph_ldr_star_lqr.yaml
"$P" check "$STAR"
echo "metrics in m (seed 000 measured e3d_max <= 6.5 mm, e1..e3_max <= 6.0 / 5.8 / 6.0 mm):"
"$P" sim "$STAR" --metrics-json out/star_metrics.json --trace out/star.csv \
  --signals ref.p,robot.true_p,e3d.y,rho.y1,rho.y2,rho.y3,robot.true_q,cmd.y
/usr/bin/python3 tools/plot_ph_ldr.py out/star.csv -o out/star.png --title "PH-LDR star loop (seed 000 §5.1), force-state LQR"
"$P" graph "$STAR" -o out/star.svg
"$P" test diagrams/seeds/ph_ldr_star_lqr.test.yaml
echo "demo: figure out/star.png, trace out/star.csv, metrics out/star_metrics.json, diagram out/star.svg"
