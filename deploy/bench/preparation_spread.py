#!/usr/bin/env python3
"""The effect of the bed's preparation, from a study over deposition_method and seed.

    python3 deploy/bench/preparation_spread.py DIR[=NOTE] [DIR[=NOTE] ...]

Each DIR is the output of `talus-engine study` (its runs/ keep each scene and outcome), pooled.
A preparation is the deposition method plus the options set away from their defaults (e.g.
"cut tsf 0.4"). Per preparation:
the beds (H reached, interior and top-layer porosity, surface roughness, floating grains) and,
for each impact metric, the mean and the standard deviation over the seeds and locations; then
the difference of each preparation's mean from the first one's against the spread within
them (pooled s): a ratio well above 1 means the preparation moves the answer more than the seed
does.
"""
import glob
import json
import math
import os
import sys

METRICS = ["max_f_boul", "t_max_f_boul", "impact_duration", "rebound_velocity", "max_penetration",
           "final_penetration"]


def stats(values):
    n = len(values)
    if n == 0:
        return None, None, 0
    mean = sum(values) / n
    s = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else float("nan")
    return mean, s, n


# The deposition options that name a preparation, with their defaults from their one home
# (schemas/scene.schema.json "deposition"); a run's group is its method plus each option it sets
# away from the default.
SCHEMA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "schemas", "scene.schema.json")
SHORT = {"time_step_factor": "tsf", "friction_deg": "phi", "damping": "damping", "settle_ratio": "ratio"}


def defaults():
    with open(SCHEMA) as f:
        props = json.load(f)["properties"]["deposition"]["properties"]
    return {key: props[key]["default"] for key in SHORT}


def preparation(deposition, default):
    label = deposition.get("method", "cut")
    for key, short in SHORT.items():
        if key in deposition and deposition[key] != default[key]:
            label += f" {short} {deposition[key]:g}"
    return label


def ratio(a, b):
    """|difference of the means| / pooled s of two samples, or None when it is not defined."""
    (m1, s1, n1), (m2, s2, n2) = stats(a), stats(b)
    if m1 is None or m2 is None or n1 < 2 or n2 < 2:
        return None
    pooled = math.sqrt(((n1 - 1) * s1 ** 2 + (n2 - 1) * s2 ** 2) / (n1 + n2 - 2))
    return abs(m1 - m2) / pooled if pooled > 0 else math.inf


def values(runs, method, metric, location=None):
    return [r["metrics"][metric] for r in runs if r["method"] == method
            and (location is None or r["location"] == location)
            and isinstance(r["metrics"].get(metric), (int, float)) and r["metrics"][metric] != -1]


def main(dirs):
    default = defaults()
    runs = []
    for arg in dirs:
        # DIR=NOTE adds NOTE to the preparation of every run of DIR (runs of an older engine,
        # whose scenes leave out an option whose default has changed since: e.g. "tsf 0.2")
        out, _, note = arg.partition("=")
        for path in sorted(glob.glob(os.path.join(out, "runs", "*.json"))):
            with open(path) as f:
                d = json.load(f)
            o = d["outcome"]
            if not o["ok"]:
                print(f"{os.path.basename(path)}: {o['code']}: {o['message']}")
                continue
            scene = d["scene"]
            label = preparation(scene.get("deposition", {}), default)
            runs.append({"method": f"{label} {note}" if note else label,
                         "seed": scene["medium"].get("seed", 1),
                         "location": (scene["boulder"].get("x"), scene["boulder"].get("y")),
                         "metrics": o["metrics"], "sample": o["run"]["sample"]})
    # The default preparation first: the others are compared with it.
    methods = sorted({r["method"] for r in runs}, key=lambda m: (m != "cut", m))
    print("beds:")
    seen = set()
    for r in sorted(runs, key=lambda r: (r["method"], r["seed"])):
        key = (r["method"], r["seed"])
        if key in seen:
            continue
        seen.add(key)
        s, q = r["sample"], r["sample"]["quality"]
        print(f"  {r['method']:12s} seed {r['seed']}: H {s['height']:.3f} m (target {s['target']:.3f}), "
              f"porosity {s['porosity']:.3f}, top layers {q['top_porosity']:.3f}, "
              f"coordination {s['coordination']:.2f}, "
              f"surface {q['surface']['min']:.2f}..{q['surface']['max']:.2f} m "
              f"(roughness {q['surface']['roughness']:.3f} m), floating {q['floating_fraction']:.4f}, "
              f"{s['steps']} steps")
    print("impacts (mean +- s over seeds and locations):")
    header = f"  {'metric':18s}" + "".join(f" {m:>24s}" for m in methods)
    if len(methods) > 1:
        header += f"   |difference to {methods[0]}| / pooled s"
    print(header)
    for metric in METRICS:
        cells = []
        for m in methods:
            mean, s, n = stats(values(runs, m, metric))
            cells.append(f"{mean:.4g} +- {s:.2g} (n {n})" if mean is not None else "-")
        ratios = [ratio(values(runs, methods[0], metric), values(runs, m, metric)) for m in methods[1:]]
        print(f"  {metric:18s}" + "".join(f" {c:>24s}" for c in cells) + "   " +
              " ".join("-" if x is None else f"{x:.2f}" for x in ratios))
    # The locations differ from each other more than seeds do at one location: the same ratio
    # within each location (over the seeds only) keeps the two spreads apart.
    locations = sorted({r["location"] for r in runs}, key=lambda p: (p[0] is None, p))
    if len(locations) > 1 and len(methods) > 1:
        print("per location (x, y): |difference to " + methods[0] + "| / pooled s over the seeds")
        for metric in METRICS:
            cells = []
            for loc in locations:
                rs = [ratio(values(runs, methods[0], metric, loc), values(runs, m, metric, loc)) for m in methods[1:]]
                cells.append("/".join("-" if x is None else f"{x:.2f}" for x in rs))
            print(f"  {metric:18s}" + "".join(f" {c:>10s}" for c in cells))
        print("  " + " " * 18 + "".join(f" {str(loc):>10s}" for loc in locations))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
