#!/usr/bin/env bash
# The README test command: install what is missing, configure, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
BUILD=${BUILD_DIR:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
# Every test but the Slurm ones; then the Slurm ones, which mostly wait on the cluster (one waits
# out two time limits, 3 min), while ThreadSanitizer's build of the daemon's unit tests (the store,
# the worker pool, the HTTP server and the API in process) compiles beside them at low priority
# and runs; either failing fails the command.
ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)" -E '^Slurm\.'
ctest --test-dir "$BUILD" --output-on-failure -R '^Slurm\.' &
slurm=$!
tsan_log="$BUILD/tsan.log"
tsan=0
nice -n 19 bash deploy/sanitize.sh tsan daemon_unit_tests >"$tsan_log" 2>&1 || tsan=$?
slurm_rc=0
wait "$slurm" || slurm_rc=$?
tail -n 5 "$tsan_log"
if [ "$tsan" -ne 0 ]; then
  echo "ThreadSanitizer run failed (rc $tsan); its log: $tsan_log" >&2
  grep -n -A 30 "WARNING: ThreadSanitizer\|FAILED\|error:" "$tsan_log" | head -120 >&2 || true
fi
[ "$tsan" -eq 0 ] && [ "$slurm_rc" -eq 0 ]
