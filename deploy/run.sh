#!/usr/bin/env bash
# The README run command: install what is missing, build (Release), start talusd on the
# embedded default (SQLite under var/, local workers = cores), submit the bundled campaign,
# show its progress, and print its bouncing occurrence diagram.
#
#   TALUS_CAMPAIGN=FILE  campaign to run (default: the bundled 2D diagram)
#   TALUS_PORT=N         port of talusd (default 8080)
#   TALUS_STOP=1         stop talusd at the end (default: it keeps serving the dashboard)
#
# Re-running reuses finished results: a campaign is identified by its content, so the same
# spec returns the campaign already known (and talusd, if still running, is reused too).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
BUILD=${BUILD_DIR:-build}
# A new build directory is configured Release; an existing one is built as it is configured (the
# test command runs this in its sanitized tree).
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target talusd talus-engine
CAMPAIGN=${TALUS_CAMPAIGN:-schemas/examples/campaigns/campaign-2d-diagram.json}
PORT=${TALUS_PORT:-8080}
DATA=${TALUS_DATA:-var}
URL="http://127.0.0.1:$PORT"
mkdir -p "$DATA"

if python3 -c "import urllib.request,sys; urllib.request.urlopen('$URL/healthz', timeout=2)" 2>/dev/null; then
  echo "talusd already serving at $URL"
  started=""
else
  nohup "$BUILD/api/talusd" --listen "127.0.0.1:$PORT" --data-dir "$DATA" \
    --engine "$BUILD/engine/talus-engine" > "$DATA/talusd.log" 2>&1 &
  started=$!
  echo "$started" > "$DATA/talusd.pid"
  for _ in $(seq 100); do
    python3 -c "import urllib.request; urllib.request.urlopen('$URL/healthz', timeout=1)" 2>/dev/null && break
    sleep 0.2
  done
  echo "talusd started at $URL (pid $started, log $DATA/talusd.log)"
fi

status=0
python3 deploy/main_job.py --url "$URL" --campaign "$CAMPAIGN" --out "$DATA" || status=$?
if [ -n "$started" ] && [ "${TALUS_STOP:-0}" = 1 ]; then
  kill "$started" 2>/dev/null || true
  wait "$started" 2>/dev/null || true
  echo "talusd stopped"
elif [ -n "$started" ]; then
  echo "talusd keeps serving the dashboard at $URL/ (stop it with: kill $started)"
fi
exit "$status"
