#!/usr/bin/env bash
# Sets up, builds, and runs the main demonstration (README, first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)
cmake -S . -B build "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${PLCRT_JOBS:-2}" --target plcrt
mkdir -p out
DEMO=${PLCRT_DEMO:-diagrams/examples/pid_fopdt.yaml}
./build/tools/plcrt check "$DEMO"
./build/tools/plcrt sim "$DEMO" --trace out/demo.csv --metrics-json out/demo_metrics.json --plot out/demo.png
./build/tools/plcrt graph "$DEMO" -o out/demo.svg
echo "demo: trace out/demo.csv, metrics out/demo_metrics.json, plot out/demo.png, diagram out/demo.svg"
