#!/usr/bin/env bash
# Sanitizer builds of the tree (CMakeLists.txt: TALUS_SANITIZE), each in a build directory of its
# own from its CMake preset (an initial cache: deploy/cmake/asan.cmake, tsan.cmake), then their tests:
#   bash deploy/sanitize.sh asan [-E REGEX] [TARGET ... [-- ARGS]]  # ASan + UBSan (LeakSanitizer on): build-asan
#   bash deploy/sanitize.sh tsan [-E REGEX] [TARGET ... [-- ARGS]]  # ThreadSanitizer: build-tsan
# Without targets the whole tree is built and every test runs (asan: the whole suite; tsan: the
# daemon's tests but Slurm's), but those whose name matches -E REGEX; with targets only those are
# built, and the test executables among them run, with ARGS (e.g. --gtest_filter=...). The first
# report is fatal. BUILD_DIR=DIR builds in DIR instead.
# Sanitized code runs slower (the engine's contact loop about 4.5 times, ASan + UBSan at -O1): the
# tests' limits are 10 times longer in a sanitized tree (CMakeLists.txt: talus_timeout).
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-}
case $kind in
  asan) exclude=''; label='' ;;
  tsan) exclude='^Slurm\.'; label=daemon ;;
  *) echo "usage: $0 asan|tsan [-E REGEX] [TARGET ... [-- ARGS]]" >&2; exit 2 ;;
esac
shift
if [ "${1:-}" = -E ]; then
  exclude=${exclude:+$exclude|}$2
  shift 2
fi
targets=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do targets+=("$1"); shift; done
[ "${1:-}" = -- ] && shift
BUILD=${BUILD_DIR:-build-$kind}
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
if [ "$kind" = asan ]; then bash deploy/setup.sh clang-14 libclang-rt-14-dev; fi
# The build's settings (compiler, flags, sanitizers): the preset deploy/cmake/$kind.cmake.
# An existing tree keeps its cache (an initial cache sets only what is not set yet).
[ -f "$BUILD/CMakeCache.txt" ] || cmake -C "deploy/cmake/$kind.cmake" -S . -B "$BUILD" >/dev/null
if [ ${#targets[@]} -eq 0 ]; then
  cmake --build "$BUILD" -j"$(nproc)"
  ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)" ${exclude:+-E "$exclude"} ${label:+-L "$label"}
else
  cmake --build "$BUILD" -j"$(nproc)" --target "${targets[@]}"
  for t in "${targets[@]}"; do
    exe=$(find "$BUILD/tests" -type f -name "$t" -perm -u+x | head -1)
    if [ -n "$exe" ]; then "$exe" "$@"; fi
  done
fi
