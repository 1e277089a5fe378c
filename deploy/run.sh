#!/usr/bin/env bash
# The README run command: install what is missing, build (Release), run the main job.
#
# Until talusd (campaigns, diagrams) lands, the main job is one impact scene on the engine:
# schemas/examples/impact.json (2D, H = 10 R_m, R_b = 2 R_m, 20 m/s), whose metrics and
# bouncing verdict are printed; series and metrics are written under var/example/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
BUILD=${BUILD_DIR:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target talus-engine
"$BUILD/engine/talus-engine" run schemas/examples/impact.json --out var/example --cache var/cache
python3 - var/example/metrics.json <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
metrics = m.get("metrics", m)
keys = ["bounced", "max_f_boul", "t_max_f_boul", "impact_duration", "rebound_velocity",
        "max_penetration", "max_df_bott", "amplification", "wave_speed", "lateral_ok",
        "energy_drift", "impulse_error", "r_n", "r_e"]
print("\nimpact of a 0.4 m boulder at 20 m/s on a 2 m layer (2D):")
for k in keys:
    if k in metrics:
        print(f"  {k:18s} {metrics[k]}")
PY
