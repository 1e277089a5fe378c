#!/usr/bin/env bash
# Sanitizer builds of the tree (CMakeLists.txt: TALUS_SANITIZE), each in a build directory of its
# own from its CMake preset (an initial cache: deploy/cmake/asan.cmake, tsan.cmake), then their tests:
#   bash deploy/sanitize.sh asan [TARGET ...]   # AddressSanitizer + UBSan (LeakSanitizer on): build-asan
#   bash deploy/sanitize.sh tsan [TARGET ...]   # ThreadSanitizer: build-tsan
# Without targets the whole tree is built and every test runs but the main job's (asan: its
# deploy/run.sh builds the tree anew in Release) or the daemon's tests but Slurm's (tsan); with
# targets only those are built, and the test executables among them run. The first report is
# fatal.
# Sanitized runs are slow (the engine's contact loop about 10 times, UBSan's checks): the tests'
# limits are 10 times longer in a sanitized tree (CMakeLists.txt: talus_timeout).
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-}
case $kind in
  asan) exclude='^MainJob\.'; label='' ;;
  tsan) exclude='^Slurm\.'; label=daemon ;;
  *) echo "usage: $0 asan|tsan [TARGET ...]" >&2; exit 2 ;;
esac
shift
BUILD=build-$kind
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
if [ "$kind" = asan ]; then bash deploy/setup.sh clang-14 libclang-rt-14-dev; fi
# The build's settings (compiler, flags, sanitizers): the preset deploy/cmake/$kind.cmake.
cmake -C "deploy/cmake/$kind.cmake" -S . -B "$BUILD" >/dev/null
if [ $# -eq 0 ]; then
  cmake --build "$BUILD" -j"$(nproc)"
  ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)" -E "$exclude" ${label:+-L "$label"}
else
  cmake --build "$BUILD" -j"$(nproc)" --target "$@"
  for t in "$@"; do
    exe=$(find "$BUILD/tests" -type f -name "$t" -perm -u+x | head -1)
    if [ -n "$exe" ]; then "$exe"; fi
  done
fi
