#!/usr/bin/env bash
# libFuzzer on the CAN decoders (fuzz/): frames, the SDO client and server, the EDS reader.
# Builds fuzz/ with clang into BUILD_DIR/fuzz, seeds each corpus (the shipped EDS files, an SDO
# round trip, frames of every length), and runs each target SECONDS (default 60). A crash, a
# sanitizer report, a failed property, a leak, an input slower than 10 s or above 1 GB fails the
# run and leaves the input in BUILD_DIR/fuzz/findings/. Exit 77: clang or libFuzzer is missing.
#   tools/fuzz_can.sh BUILD_DIR [SECONDS]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:?usage: fuzz_can.sh BUILD_DIR [SECONDS]}
SECS=${2:-60}
OUT=$BUILD/fuzz
CXX=$(command -v clang++ || true)
if [ -z "$CXX" ]; then echo "SKIP: clang++ is not installed (Debian: apt-get install clang libclang-rt-14-dev)"; exit 77; fi
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' \
     | "$CXX" -x c++ -fsanitize=fuzzer - -o /dev/null 2>/dev/null; then
  echo "SKIP: $CXX cannot link -fsanitize=fuzzer (the libFuzzer runtime, Debian libclang-rt-14-dev, is missing)"; exit 77
fi
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)
cmake -S "$ROOT/fuzz" -B "$OUT" "${GEN[@]}" -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_BUILD_TYPE=None >/dev/null
cmake --build "$OUT" -j"${PLCRT_JOBS:-2}"

mkdir -p "$OUT/corpus/eds" "$OUT/corpus/sdo" "$OUT/corpus/can_frames" "$OUT/findings"
for f in "$ROOT"/io/eds/*.eds; do { printf '\005'; cat "$f"; } > "$OUT/corpus/eds/$(basename "$f")"; done
# A clean round trip of 7 bytes; a raw expedited write to 6411h sub 1; a segmented upload of 1008h.
printf '\002\007ABCDEFG\000' > "$OUT/corpus/sdo/roundtrip"
printf '\000\000\000\010\053\021\144\001\064\022\000\000' > "$OUT/corpus/sdo/expedited"
printf '\001\010\020\000\200' > "$OUT/corpus/sdo/upload"
for n in 0 1 2 4 8; do printf "\\205\\000\\$(printf %o "$n")\\001\\002\\003\\004\\005\\006\\007\\010" > "$OUT/corpus/can_frames/len$n"; done

status=0
for t in can_frames sdo eds; do
  echo "== fuzz_$t: $SECS s =="
  # -detect_leaks stays on (ASan's default); -rss_limit_mb bounds memory, -timeout one input.
  if ! "$OUT/fuzz_$t" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 \
       -artifact_prefix="$OUT/findings/$t-" "$OUT/corpus/$t" 2>"$OUT/$t.log"; then
    status=1
    tail -40 "$OUT/$t.log"
    echo "fuzz_$t: FAILED; the input is in $OUT/findings/"
  else
    grep -E "DONE|stat::peak_rss_mb" "$OUT/$t.log" | tail -2
  fi
done
exit $status
