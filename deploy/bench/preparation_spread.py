#!/usr/bin/env python3
"""The effect of the bed's preparation, from a study over deposition_method and seed.

    python3 deploy/bench/preparation_spread.py DIR

DIR is the output of `talus-engine study` (its runs/ keep each scene and outcome). Per method:
the beds (H reached, interior and top-layer porosity, surface roughness, floating grains) and,
for each impact metric, the mean and the standard deviation over the seeds and locations; then
the difference of the method means against the spread within a method (pooled s): a ratio
well above 1 means the method moves the answer more than the seed does.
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


def main(out):
    runs = []
    for path in sorted(glob.glob(os.path.join(out, "runs", "*.json"))):
        with open(path) as f:
            d = json.load(f)
        o = d["outcome"]
        if not o["ok"]:
            print(f"{os.path.basename(path)}: {o['code']}: {o['message']}")
            continue
        scene = d["scene"]
        runs.append({"method": scene.get("deposition", {}).get("method", "cut"),
                     "seed": scene["medium"].get("seed", 1),
                     "metrics": o["metrics"], "sample": o["run"]["sample"]})
    methods = sorted({r["method"] for r in runs})
    print("beds:")
    seen = set()
    for r in sorted(runs, key=lambda r: (r["method"], r["seed"])):
        key = (r["method"], r["seed"])
        if key in seen:
            continue
        seen.add(key)
        s, q = r["sample"], r["sample"]["quality"]
        print(f"  {r['method']:5s} seed {r['seed']}: H {s['height']:.3f} m (target {s['target']:.3f}), "
              f"porosity {s['porosity']:.3f}, top layers {q['top_porosity']:.3f}, "
              f"surface {q['surface']['min']:.2f}..{q['surface']['max']:.2f} m "
              f"(roughness {q['surface']['roughness']:.3f} m), floating {q['floating_fraction']:.4f}")
    print("impacts (mean +- s over seeds and locations):")
    header = f"  {'metric':18s}" + "".join(f" {m:>24s}" for m in methods) + "   |difference| / pooled s"
    print(header)
    for metric in METRICS:
        cells, summary = [], []
        for m in methods:
            vals = [r["metrics"][metric] for r in runs if r["method"] == m
                    and isinstance(r["metrics"].get(metric), (int, float)) and r["metrics"][metric] != -1]
            mean, s, n = stats(vals)
            summary.append((mean, s, n))
            cells.append(f"{mean:.4g} +- {s:.2g} (n {n})" if mean is not None else "-")
        ratio = ""
        if len(summary) == 2 and all(x[0] is not None and x[2] > 1 for x in summary):
            (m1, s1, n1), (m2, s2, n2) = summary
            pooled = math.sqrt(((n1 - 1) * s1 ** 2 + (n2 - 1) * s2 ** 2) / (n1 + n2 - 2))
            ratio = f"{abs(m1 - m2) / pooled:.2f}" if pooled > 0 else "inf"
        print(f"  {metric:18s}" + "".join(f" {c:>24s}" for c in cells) + f"   {ratio}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
