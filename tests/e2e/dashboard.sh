#!/usr/bin/env bash
# End to end, as a person would: talusd runs a tiny campaign to completion through the README's
# client (deploy/main_job.py), then headless Chromium loads the dashboard; the rendered DOM must
# show the campaign, its progress, the diagram and the case table, with no script error. Then a
# fidelity study (STUDY.json) runs to completion and its view must show the chart and the
# variants, the failed one named; then a job with the analyses of the layer's inside shows their
# panels, its 2D chain network and its frames' link.
#
#   tests/e2e/dashboard.sh TALUSD ENGINE CAMPAIGN.json STUDY.json [ARTIFACT_DIR]
set -euo pipefail
TALUSD=$1 ENGINE=$2 CAMPAIGN=$3 STUDY=$4 ART=${5:-${TMPDIR:-/tmp}/talus-e2e}
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CHROME=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROME" ]; then echo "FAIL: chromium is not installed (deploy/setup.sh installs it)"; exit 1; fi
mkdir -p "$ART"
data=$(mktemp -d)
"$TALUSD" --listen 127.0.0.1:0 --data-dir "$data" --workers 2 --engine "$ENGINE" \
  --port-file "$data/port" --log-level warn 2> "$data/talusd.log" &
pid=$!
cleanup() { kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$data"; }
trap cleanup EXIT
for _ in $(seq 100); do [ -s "$data/port" ] && break; sleep 0.1; done
[ -s "$data/port" ] || { echo "FAIL: talusd did not start"; cat "$data/talusd.log"; exit 1; }
URL="http://127.0.0.1:$(cat "$data/port")"
python3 "$ROOT/deploy/main_job.py" --url "$URL" --campaign "$CAMPAIGN" --out "$data" --poll 0.5 > "$data/client.log"
tail -n 15 "$data/client.log"

flags=(--headless --no-sandbox --disable-gpu --disable-quic --disable-background-networking
       --disable-component-update --disable-sync --no-first-run --user-data-dir="$data/chrome"
       --virtual-time-budget=20000 --window-size=1366,1000)
"$CHROME" "${flags[@]}" --enable-logging=stderr --v=0 --dump-dom "$URL/" > "$data/dom.html" 2> "$data/chrome.log" || true
"$CHROME" "${flags[@]}" --screenshot="$ART/dashboard.png" "$URL/" > /dev/null 2>&1 || true
cp "$data/dom.html" "$ART/dashboard-dom.html"
echo "screenshot: $ART/dashboard.png"
echo "rendered DOM: $ART/dashboard-dom.html"

name=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["name"])' "$CAMPAIGN")
fail=0
check() { if grep -q -- "$2" "$data/dom.html"; then echo "ok: $1"; else echo "FAIL: $1 (no '$2' in the DOM)"; fail=1; fi; }
check "campaign listed by name" ">$name<"
check "progress bar" 'class="bar"'
check "campaign finished" 'all finished'
check "diagram rendered (server SVG)" '<svg'
check "case table filled" 'data-case="0"'
check "verdicts shown" 'class="bounce"\|class="no_bounce"'

# The study: submitted, waited for (a condition, polled), then its view.
curl -sf -X POST -H 'Content-Type: application/json' --data @"$STUDY" "$URL/v1/studies" > "$data/study.json"
sid=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["id"])' "$data/study.json")
# Waits (a condition, polled) for the resource at $1 to be completed; fails the run if not.
wait_completed() {
  local st=""
  for _ in $(seq 1200); do
    st=$(curl -sf "$URL$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["state"])')
    [ "$st" = completed ] && return 0
    sleep 0.25
  done
  echo "FAIL: $1 did not complete ($st)"; fail=1
}
wait_completed "/v1/studies/$sid"
"$CHROME" "${flags[@]}" --enable-logging=stderr --v=0 --dump-dom "$URL/#study=$sid" > "$data/study-dom.html" 2>> "$data/chrome.log" || true
"$CHROME" "${flags[@]}" --screenshot="$ART/study.png" "$URL/#study=$sid" > /dev/null 2>&1 || true
cp "$data/study-dom.html" "$ART/study-dom.html"
echo "study screenshot: $ART/study.png"
scheck() { if grep -q -- "$2" "$data/study-dom.html"; then echo "ok: $1"; else echo "FAIL: $1 (no '$2' in the study DOM)"; fail=1; fi; }
sname=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["name"])' "$STUDY")
scheck "study listed by name" ">$sname<"
scheck "cost-error chart rendered (server SVG)" 'class="front"'
scheck "variant table filled" '>reference<'
scheck "failed variant named" '>unstable<'
# A job with the analyses of the layer's inside: one case of the campaign, one location, its
# energy propagation, force chains and frames; its view (#job=<id>) must show the analyses'
# panels, the 2D chain network as SVG and the frames' zip link.
python3 - "$CAMPAIGN" > "$data/analysed.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["name"] = "analysed"
c["grid"] = {"boulder_radius_rm": [2], "thickness_rm": [8]}
c["locations"]["per_side"] = 1
c["analysis"] = {"energy_propagation": {"interval": 0.02}, "force_chains": {"interval": 0.02, "dt_b": 0.02},
                 "frames": {"interval": 0.02}}
print(json.dumps(c))
PY
aid=$(curl -sf -X POST -H 'Content-Type: application/json' --data @"$data/analysed.json" "$URL/v1/campaigns" |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
wait_completed "/v1/campaigns/$aid"
job=$(curl -sf "$URL/v1/campaigns/$aid/jobs" | python3 -c 'import json,sys; print(json.load(sys.stdin)["jobs"][0]["id"])')
"$CHROME" "${flags[@]}" --enable-logging=stderr --v=0 --dump-dom "$URL/#job=$job" > "$data/job-dom.html" 2>> "$data/chrome.log" || true
"$CHROME" "${flags[@]}" --screenshot="$ART/job.png" "$URL/#job=$job" > /dev/null 2>&1 || true
cp "$data/job-dom.html" "$ART/job-dom.html"
echo "job screenshot: $ART/job.png"
# (Patterns the page's own script text cannot match: rendered values, not template literals.)
jcheck() { if grep -E -q -- "$2" "$data/job-dom.html"; then echo "ok: $1"; else echo "FAIL: $1 (no '$2' in the job DOM)"; fail=1; fi; }
jcheck "job opened" "id=\"job-title\">Job $job "
jcheck "energy propagation panel shown" '<div id="ep-box">'
jcheck "force chain panel shown" '<div id="fc-box">'
jcheck "2D chain network drawn (SVG polylines)" '<polyline fill="none" stroke="hsl\([0-9]+,70%,40%\)"'
jcheck "frames zip linked" "href=\"/v1/jobs/$job/frames.zip\""
# A calibration of two tiny biaxial tests: its view (#campaign=<id>) must show its title, the
# verdict against the target, the envelope's row and the tests' job links.
cid=$(curl -sf -X POST -H 'Content-Type: application/json' "$URL/v1/campaigns" --data '{"kind": "calibration",
  "name": "tiny calibration", "dimension": 2, "triaxial": {"grains": 150, "max_axial_strain": 0.01,
  "series_strain": 0.001}, "confining_pressures": [100000, 200000], "target": {"friction_deg": 25,
  "tolerance_deg": 20}}' | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
wait_completed "/v1/campaigns/$cid"
"$CHROME" "${flags[@]}" --enable-logging=stderr --v=0 --dump-dom "$URL/#campaign=$cid" > "$data/cal-dom.html" 2>> "$data/chrome.log" || true
"$CHROME" "${flags[@]}" --screenshot="$ART/calibration.png" "$URL/#campaign=$cid" > /dev/null 2>&1 || true
ccheck() { if grep -E -q -- "$2" "$data/cal-dom.html"; then echo "ok: $1"; else echo "FAIL: $1 (no '$2' in the calibration DOM)"; fail=1; fi; }
ccheck "calibration opened" 'id="cal-title">tiny calibration · calibration<'
ccheck "verdict shown" 'id="cal-result">(pass|fail)<'
ccheck "tests linked to their jobs" ">$cid-0-1<"
if grep -E "Uncaught|CONSOLE.*(Error|error)" "$data/chrome.log" > "$data/console-errors"; then
  echo "FAIL: console errors:"; cat "$data/console-errors"; fail=1
else
  echo "ok: no console errors"
fi
[ -s "$ART/dashboard.png" ] && echo "ok: screenshot saved" || { echo "FAIL: no screenshot"; fail=1; }
exit "$fail"
