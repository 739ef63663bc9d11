#!/usr/bin/env bash
# Wall time (ms, as the caller sees it) and peak memory (max RSS, /usr/bin/time) of `plcrt check` on generated chains of 1k / 10k / 100k math.gain
# blocks (tools/gen_chain.py) and on the largest shipped diagram (the most blocks after
# subsystems are flattened, as `plcrt check` counts them). Each file is checked REPEAT times;
# the range of wall times (min-max) and the largest max RSS are printed, since on a shared
# machine one run says little.
# Usage: bench_check.sh PLCRT SRC_DIR [REPEAT]   (REPEAT defaults to 5)
set -euo pipefail
PLCRT=$(realpath "$1")
SRC=$(realpath "$2")
REPEAT=${3:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for n in 1000 10000 100000; do python3 "$SRC/tools/gen_chain.py" "$n" > "$work/chain$n.yaml"; done

# The largest shipped diagram: the one `plcrt check` reports the most blocks for.
cd "$SRC"
largest="" most=-1
while IFS= read -r f; do
  if grep -qE '^(inputs|outputs):' "$f"; then continue; fi
  line=$("$PLCRT" check "$f" 2>/dev/null | head -1 || true)
  n=$(sed -nE 's/.*: ok \(([0-9]+) blocks?.*/\1/p' <<<"$line")
  if [ -n "$n" ] && [ "$n" -gt "$most" ]; then most=$n largest=$f; fi
done < <(find diagrams -name '*.yaml' ! -name '*.test.yaml' ! -name '*.station.yaml' | grep -vE '/(tables|rules|data|fuzzy|machines)/' | LC_ALL=C sort)

range() {  # lo hi value -> "lo hi", widened to include value
  awk -v a="$1" -v b="$2" -v v="$3" 'BEGIN { print (a == "" || v < a) ? v : a, (b == "" || v > b) ? v : b }'
}
measure() {  # label file
  local label=$1 file=$2 lo="" hi="" clo="" chi="" rss=0
  for _ in $(seq "$REPEAT"); do
    t0=$(date +%s%N)
    /usr/bin/time -f '%M %U %S' -o "$work/time" "$PLCRT" check "$file" > /dev/null
    t1=$(date +%s%N)
    wall=$(( (t1 - t0) / 1000000 ))
    read -r kb user sys < "$work/time"
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%d", (u + s) * 1000 }')
    read -r lo hi < <(range "$lo" "$hi" "$wall")
    read -r clo chi < <(range "$clo" "$chi" "$cpu")
    [ "$kb" -gt "$rss" ] && rss=$kb
  done
  # CPU (user + sys, 10 ms resolution) is what the process itself spent; on a loaded machine
  # the wall time adds the time it waited for a core.
  printf '%-48s wall %s-%s ms  cpu %s-%s ms  max RSS %d MB\n' "$label" "$lo" "$hi" "$clo" "$chi" $((rss / 1024))
}
echo "plcrt check, $REPEAT runs each, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for n in 1000 10000 100000; do measure "chain of $n math.gain blocks" "$work/chain$n.yaml"; done
measure "$largest ($most blocks)" "$SRC/$largest"
