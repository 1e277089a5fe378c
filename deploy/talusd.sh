#!/usr/bin/env bash
# Builds talusd and talus-engine (Release) when needed and runs the daemon in the foreground:
#
#   deploy/talusd.sh [talusd flags...]      e.g. deploy/talusd.sh --workers 2 --log-level debug
#
# Defaults: listens on 127.0.0.1:8080, data (SQLite file, sample cache, worker logs) in ./var,
# one worker per core. Set TALUS_TOKEN (read by talusd itself, so it stays off the command line)
# to require a bearer token for POSTs; TALUS_DATA the data directory; BUILD_DIR picks the
# build directory (default build), JOBS the build parallelism (default: cores).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD_DIR:-build}
if [ ! -x "$BUILD/api/talusd" ] || [ ! -x "$BUILD/engine/talus-engine" ] || [ -n "${REBUILD:-}" ]; then
  bash deploy/setup.sh
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j"${JOBS:-$(nproc)}" --target talusd talus-engine
fi
args=(--data-dir "${TALUS_DATA:-var}" --engine "$BUILD/engine/talus-engine")
exec "$BUILD/api/talusd" "${args[@]}" "$@"
