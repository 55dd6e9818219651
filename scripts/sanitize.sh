#!/usr/bin/env bash
# The sanitized suite and the fuzzers (issue #10), in build-asan/ with clang:
#   1. AddressSanitizer + UBSan build of the core runtime, the file source and cloud readers, the
#      robot and controller loaders, the test plugins and the libFuzzer harnesses;
#   2. the sanitized tests: crease_core_tests, crease_format_tests, crease_robot_tests,
#      crease_reliability_tests (the crease executable on bad descriptors, clouds, plugins);
#   3. every fuzzer replays its regression corpus (tests/fuzz/regressions/<harness>), then runs
#      FUZZ_SECONDS (default 20) from the generated seeds.
# Not sanitized here, for CI time (a full ASan build takes 14-18 min on 2 cores): the perception
# plugins and their tests (crease_plugin_tests), the simulator (crease_sim_tests,
# crease_recovery_tests), crease_cli_tests, and TaskPriority.ConvergesOnRandomReachableTargets-
# WithinLimits (several minutes sanitized). `SANITIZE_ALL=1 bash scripts/sanitize.sh` builds
# and runs the whole suite sanitized (~1 h).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
B=build-asan
FUZZ_SECONDS="${FUZZ_SECONDS:-20}"
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCREASE_FUZZ=ON -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g" >/dev/null
harnesses=(pcd ply descriptor robot controller)
tests=(crease_core_tests crease_format_tests crease_robot_tests crease_reliability_tests)
targets=("${tests[@]}" crease_fuzz_seeds)
for h in "${harnesses[@]}"; do targets+=("crease_fuzz_$h"); done
echo "sanitize: building ${targets[*]}"
if [ "${SANITIZE_ALL:-0}" = 1 ]; then cmake --build "$B" -j"$(nproc)"; else cmake --build "$B" -j"$(nproc)" --target "${targets[@]}"; fi
# Leaks are reported too; halt on the first UBSan finding so that it fails the run.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if [ "${SANITIZE_ALL:-0}" = 1 ]; then
  ctest --test-dir "$B" --output-on-failure -j"$(nproc)" -E "NOT_BUILT"
else
  for t in "${tests[@]}"; do
    echo "sanitize: $t"
    # The one slow numeric test (7 s plain, several minutes sanitized: Eigen with every access
    # checked) runs in the plain suite only.
    "$B/bin/$t" --gtest_brief=1 --gtest_filter="-TaskPriority.ConvergesOnRandomReachableTargetsWithinLimits"
  done
fi
seeds="$B/fuzz-seeds"
rm -rf "$seeds" && "$B/bin/crease_fuzz_seeds" "$seeds" >/dev/null
for h in "${harnesses[@]}"; do
  echo "sanitize: fuzz $h: replay $(ls tests/fuzz/regressions/$h | wc -l) regression inputs, then ${FUZZ_SECONDS} s"
  "$B/bin/crease_fuzz_$h" -runs=0 "tests/fuzz/regressions/$h" 2>"$B/fuzz-$h-replay.log" || { cat "$B/fuzz-$h-replay.log"; exit 1; }
  corpus="$B/fuzz-corpus/$h"
  mkdir -p "$corpus"
  "$B/bin/crease_fuzz_$h" -max_total_time="$FUZZ_SECONDS" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$B/fuzz-crash-$h-" "$corpus" "$seeds/$h" "tests/fuzz/regressions/$h" 2>"$B/fuzz-$h.log" \
    || { tail -60 "$B/fuzz-$h.log"; echo "sanitize: fuzzer $h found a crash: keep it in tests/fuzz/regressions/$h"; exit 1; }
  grep -E "^Done|DONE" "$B/fuzz-$h.log" | tail -2 | sed "s/^/  /"
done
echo "sanitize: clean"
