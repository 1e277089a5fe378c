#!/usr/bin/env python3
"""What the deposition options do to a bed: README "The bed" (the settling step, the damping and
the compaction by the settling friction), reproduced.

    python3 deploy/bench/settling_sweep.py [--build build] [--only NAME ...]

Each row is a deposition scene (schemas/scene.schema.json, kind "deposition") on a 3D bed of
8 m x 8 m, H = 15 R_m (3 m), one thread, run by `talus-engine run` with an empty sample cache;
printed: grains, H, interior and top-layer porosity, coordination, settling time and steps, and
the wall time (machine-dependent; the other figures are not, whatever the thread count). A row
that does not settle prints the engine's error. No assertion: it prints figures. The whole sweep
is about 15 min on one core of the project's machine.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))

# name -> (seed, deposition options); the defaults are the scene schema's.
ROWS = {
    f"step {tsf} seed {seed}": (seed, {"time_step_factor": tsf}) for tsf in (0.2, 0.4) for seed in (1, 2, 3)
}
ROWS.update({
    "step 0.6 seed 1": (1, {"time_step_factor": 0.6}),
    "damping 0.5 step 0.2 seed 1": (1, {"damping": 0.5, "time_step_factor": 0.2}),
    "damping 0.7 step 0.2 seed 1": (1, {"damping": 0.7, "time_step_factor": 0.2}),
    "damping 0.1 seed 1": (1, {"damping": 0.1}),
    "damping 0 seed 1": (1, {"damping": 0.0}),
})
ROWS.update({f"friction {phi} seed 1": (1, {"friction_deg": phi}) for phi in (0, 2, 5, 20)})


def run(engine, name, seed, deposition, work):
    scene = {"name": name, "kind": "deposition", "dimension": 3,
             "medium": {"length": 8, "width": 8, "seed": seed, "thickness_rm": 15},
             "deposition": deposition, "run": {"threads": 1}}
    d = tempfile.mkdtemp(dir=work)
    path = os.path.join(d, "scene.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    t0 = time.monotonic()
    p = subprocess.run([engine, "run", path, "--out", d, "--cache", os.path.join(d, "cache")],
                       capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        return f"{name:30s} failed ({p.returncode}): {p.stderr.strip().splitlines()[-1] if p.stderr else ''}"
    with open(os.path.join(d, "sample.json")) as f:
        s = json.load(f)["sample"]
    return (f"{name:30s} {s['grains']:6d} grains  H {s['height']:.3f} m  porosity {s['porosity']:.4f}  "
            f"top {s['quality']['top_porosity']:.4f}  coordination {s['coordination']:.3f}  "
            f"{s['settle_time']:.2f} s simulated  {s['steps']:6d} steps  {wall:.1f} s wall")


def main():
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--build", default=os.path.join(ROOT, "build"))
    a.add_argument("--only", nargs="*", help="row names (default: all): " + "; ".join(ROWS))
    o = a.parse_args()
    engine = os.path.join(o.build, "engine", "talus-engine")
    if not os.access(engine, os.X_OK):
        sys.exit(f"no engine at {engine}: build first (bash deploy/setup.sh, cmake)")
    with tempfile.TemporaryDirectory() as work:
        for name in o.only or ROWS:
            seed, deposition = ROWS[name]
            print(run(engine, name, seed, deposition, work), flush=True)


if __name__ == "__main__":
    main()
