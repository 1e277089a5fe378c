#!/usr/bin/env bash
# The README test command: install what is missing, configure, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
BUILD=${BUILD_DIR:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)"
