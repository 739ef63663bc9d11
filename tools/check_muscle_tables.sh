#!/usr/bin/env bash
# The platform controller's tables in diagrams/seeds/tables/ are exactly what
# tools/gen_muscle_tables.py writes (ctest tables:muscle): regenerated into a temporary folder
# and compared file by file. Debian's python3 with python3-numpy (tools/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x /usr/bin/python3 ] && [ -z "${PYTHON:-}" ] && PY=/usr/bin/python3
"$PY" -c "import numpy" 2>/dev/null || { echo "check_muscle_tables: $PY has no numpy; install python3-numpy (tools/setup.sh)" >&2; exit 1; }
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
"$PY" tools/gen_muscle_tables.py "$d"
n=0
for f in "$d"/*.yaml; do
  cmp -s "$f" "diagrams/seeds/tables/$(basename "$f")" || { echo "check_muscle_tables: diagrams/seeds/tables/$(basename "$f") differs from what the generator writes" >&2; exit 1; }
  n=$((n + 1))
done
[ "$n" -eq 6 ] || { echo "check_muscle_tables: expected 6 tables, the generator wrote $n" >&2; exit 1; }
echo "check_muscle_tables: $n tables as generated"
