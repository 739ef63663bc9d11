#!/usr/bin/env bash
# Runs the README's five-minute tour (its first ```sh block after "## Five-minute tour") as a
# test, so the tour a newcomer types never goes stale. Usage: check_readme_tour.sh PLCRT SRC_DIR
# Works in a scratch directory (diagrams/ and tools/ linked from SRC_DIR, outputs in out/).
set -euo pipefail
PLCRT=$(realpath "$1")
SRC=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ln -s "$SRC/diagrams" "$work/diagrams"
ln -s "$SRC/tools" "$work/tools"
mkdir "$work/out"
awk '/^## Five-minute tour/ {t = 1} t && /^```sh/ {b = 1; next} b && /^```/ {exit} b {print}' "$SRC/README.md" \
  | sed "s|^plcrt=./build/tools/plcrt|plcrt=$PLCRT|" > "$work/tour.sh"
grep -q "plcrt=$PLCRT" "$work/tour.sh" || { echo "README tour: no 'plcrt=./build/tools/plcrt' line found"; exit 1; }
cd "$work"
bash -euo pipefail -x tour.sh > tour.log 2>&1 || { cat tour.log; echo "README tour failed"; exit 1; }
for f in out/star.svg out/star.json out/star.csv out/star.png out/no_pc.json out/star28.json out/junit.xml out/sweep.json out/angle.png; do
  [ -s "$f" ] || { cat tour.log; echo "README tour: $f was not written"; exit 1; }
done
echo "README tour: $(grep -c '^+ ' tour.log) commands ran"
