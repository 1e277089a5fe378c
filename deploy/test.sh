#!/usr/bin/env bash
# The README test command: install what is missing, build the tree with AddressSanitizer +
# UndefinedBehaviorSanitizer (clang, deploy/cmake/asan.cmake: build-asan) and run every test in
# it; ThreadSanitizer's build of the daemon's unit tests (the store, the worker pool, the HTTP
# server and the API in process; deploy/cmake/tsan.cmake) compiles and runs beside them at low
# priority. The Slurm tests, which mostly wait on the cluster (one waits out two time limits,
# 4 min), run beside the others. Any failure or sanitizer report fails the command.
# The Release build is the run command's (deploy/run.sh); BUILD_DIR=build TALUS_TESTS=release
# runs the same tests in it instead (no sanitizer).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${TALUS_TESTS:-asan}" = release ]; then
  bash deploy/setup.sh
  BUILD=${BUILD_DIR:-build}
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j"$(nproc)"
  exec ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)"
fi
export BUILD_DIR=${BUILD_DIR:-build-asan}
bash deploy/sanitize.sh asan all
slurm_log="$BUILD_DIR/slurm.log"
tsan_log="$BUILD_DIR/tsan.log"
bash deploy/sanitize.sh asan daemon_integration_tests -- --gtest_filter='Slurm.*' >"$slurm_log" 2>&1 &
slurm=$!
BUILD_DIR=build-tsan nice -n 19 bash deploy/sanitize.sh tsan daemon_unit_tests >"$tsan_log" 2>&1 &
tsan=$!
suite=0
nice -n 10 bash deploy/sanitize.sh asan -E '^Slurm\.' || suite=$?
slurm_rc=0 tsan_rc=0
wait "$slurm" || slurm_rc=$?
wait "$tsan" || tsan_rc=$?
for part in slurm tsan; do
  log=${part}_log rc=${part}_rc
  tail -n 3 "${!log}"
  if [ "${!rc}" -ne 0 ]; then
    echo "$part run failed (rc ${!rc}); its log: ${!log}" >&2
    grep -n -A 30 "ERROR: \|WARNING: ThreadSanitizer\|runtime error\|FAILED\|error:" "${!log}" | head -120 >&2 || true
  fi
done
[ "$suite" -eq 0 ] && [ "$slurm_rc" -eq 0 ] && [ "$tsan_rc" -eq 0 ]
