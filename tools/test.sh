#!/usr/bin/env bash
# The test command (README, .ci/run): a Release build with warnings as errors and the whole
# ctest suite (unit tests, contract tests, golden traces, diagram tests), then the threaded
# runtime tests under ThreadSanitizer, then the tests that need them once more under
# AddressSanitizer + UndefinedBehaviorSanitizer (label `sanitize`, tests/CMakeLists.txt). Each
# stage prints its wall time.
#   PLCRT_JOBS=N      parallel build jobs (default 2)
#   PLCRT_SKIP_ASAN=1 skip the sanitizer pass (local iteration only; CI runs it)
#   PLCRT_SKIP_TSAN=1 skip the ThreadSanitizer pass (local iteration only; CI runs it)
#   PLCRT_SOAK=ON     also register the long soak and fuzz runs
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${PLCRT_JOBS:-2}
# Wall time of each stage, so that a slow CI run says where its time went.
t_stage=$SECONDS
stage() { echo "-- $1: $((SECONDS - t_stage)) s (total $SECONDS s)"; t_stage=$SECONDS; }
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)

echo "== Release build (warnings are errors) =="
cmake -S . -B build "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DPLCRT_WERROR=ON -DPLCRT_SOAK="${PLCRT_SOAK:-OFF}" >/dev/null
cmake --build build -j"$JOBS"
stage "Release build"
echo "== Tests =="
ctest --test-dir build --output-on-failure -j"$JOBS"
stage "tests"

if [ "${PLCRT_SKIP_TSAN:-0}" != 1 ]; then
  echo "== ThreadSanitizer: the runtime's threaded pieces =="
  # Only plcrt_runtime and tests/threads (rings, statistics, tunable swaps, the watchdog with
  # their real threads): about a minute on two cores.
  cmake -S . -B build-tsan "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
        -DCMAKE_CXX_FLAGS="-fsanitize=thread" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" \
        -DPLCRT_WERROR=ON -DPLCRT_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build build-tsan -j"$JOBS" --target plcrt_test_threads
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ./build-tsan/tests/plcrt_test_threads
  stage "ThreadSanitizer build and tests"
fi

if [ "${PLCRT_SKIP_ASAN:-0}" != 1 ]; then
  echo "== AddressSanitizer + UndefinedBehaviorSanitizer build =="
  # -g1: line tables for the sanitizers' stack traces, without full debug info (a third faster
  # to compile: 26 s against 40 s for tests/cli/cli_test.cpp, measured).
  cmake -S . -B build-asan "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
        -DPLCRT_WERROR=ON -DPLCRT_SANITIZE=ON -DPLCRT_BUILD_BENCHMARKS=OFF >/dev/null
  # The tests that need the sanitizers (tests/CMakeLists.txt, PLCRT_SANITIZE_TESTS) and the
  # plcrt executable they run.
  cmake --build build-asan -j"$JOBS" --target plcrt_sanitize_tests
  stage "AddressSanitizer build"
  echo "== Tests under sanitizers =="
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$JOBS" -L sanitize
  stage "tests under sanitizers"
fi
