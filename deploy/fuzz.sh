#!/usr/bin/env bash
# A libFuzzer run of one fuzz target (tests/fuzz/): builds it in build-fuzz with clang 14
# (TALUS_FUZZ_ENGINE=libfuzzer, AddressSanitizer + UndefinedBehaviorSanitizer through
# TALUS_SANITIZE), then runs it on its corpus for as long as asked:
#   bash deploy/fuzz.sh NAME [--runs N] [libFuzzer flags, e.g. -max_total_time=600 -jobs=2]
# NAME: campaign, study, scene, worker_message or http. Without --runs (libFuzzer's -runs=N) nor
# -max_total_time it runs until it finds a failure. A failing input is written to
# build-fuzz/fuzz-artifacts/; the inputs it finds that reach new code to
# build-fuzz/tests/fuzz/work/NAME/ (the checked-in corpus is only read). The test command's
# Fuzz.* tests run the same targets with a seeded generator instead (tests/fuzz/driver.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: $0 campaign|study|scene|worker_message|http [--runs N] [libFuzzer flags]" >&2; exit 2; }
name=${1:-}
[ -f "tests/fuzz/fuzz_$name.cpp" ] || usage
shift
flags=()
while [ $# -gt 0 ]; do
  case $1 in
    --runs) [ $# -ge 2 ] || usage; flags+=("-runs=$2"); shift 2 ;;
    *) flags+=("$1"); shift ;;
  esac
done
bash deploy/setup.sh clang-14 libclang-rt-14-dev
BUILD=${BUILD_DIR:-build-fuzz}
CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTALUS_FUZZ_ENGINE=libfuzzer -DTALUS_SANITIZE=address,undefined >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target "fuzz_$name"
export ASAN_OPTIONS=abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
mkdir -p "$BUILD/fuzz-artifacts"
# The dictionary and corpus directories, as tests/fuzz/CMakeLists.txt lists them for ctest.
mapfile -t corpus < "$BUILD/tests/fuzz/fuzz_$name.args"
exec "$BUILD/tests/fuzz/fuzz_$name" -artifact_prefix="$BUILD/fuzz-artifacts/$name-" "${flags[@]}" "${corpus[@]}"
