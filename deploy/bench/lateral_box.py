#!/usr/bin/env python3
"""The box side the lateral check asks of a campaign's runs, per cell, and what boxes that large
would cost, from its store.

    python3 deploy/bench/lateral_box.py DATA_DIR [CAMPAIGN]

MODEL.md's lateral check holds when (L / H) t_a > T_imp: the wave reflected by the side walls
comes back after the impact. A run of layer thickness H with a wave arrival t_a and an impact
duration T_imp therefore needs a box side of at least T_imp H / t_a (H the bed's measured height). For each cell (R_b, H) this
prints the largest such side over its done runs that have both times, and how many runs have no
T_imp (F_boul never came back to zero after its peak: no box passes the check); then the job wall
the campaign's runs would take on boxes grown to what each asks (the engine's work scales with the
grains, so with the box's area at a given H: each run's wall times (L_asked / L)^2 when above 1;
runs without a T_imp left at their box), against the wall they took. The layer's own deposition on
larger boxes is not in it. Reads DATA_DIR/talus.db read-only (safe beside a running talusd);
CAMPAIGN defaults to the newest. No assertion: it prints figures.

Only the Python standard library.
"""
import argparse
import collections
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from campaign_wall import read_store  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data_dir")
    ap.add_argument("campaign", nargs="?")
    a = ap.parse_args()
    db, (cid, normalized) = read_store(a.data_dir, a.campaign, "id, normalized")
    medium = json.loads(normalized)["medium"]
    side = min(medium["length"], medium["width"])
    runs = db.execute(
        "SELECT c.radius_rm, c.thickness_rm, json_extract(r.metrics, '$.impact_duration'), "
        "json_extract(r.metrics, '$.wave_arrival'), j.wall, json_extract(r.run, '$.sample.height') "
        "FROM results r JOIN jobs j ON j.id = r.job "
        "JOIN cases c ON c.campaign = j.campaign AND c.idx = j.case_idx WHERE j.campaign = ? AND j.state = 'done'",
        (cid,)).fetchall()
    if not runs:
        sys.exit(f"campaign {cid} has no done run")
    asked = collections.defaultdict(list)
    without = collections.Counter()
    wall = grown = 0.0
    for r_b, h_rm, t_imp, t_a, w, height in runs:
        h = height or h_rm * medium["mean_radius"]  # the bed's measured H, as the engine's check takes it
        w = w or 0.0
        wall += w
        if t_imp is None or t_a is None or t_imp <= 0 or t_a <= 0:
            without[(r_b, h_rm)] += 1
            grown += w
            continue
        need = t_imp * h / t_a
        asked[(r_b, h_rm)].append(need)
        grown += w * max(1.0, (need / side) ** 2)
    keys = set(asked) | set(without)
    radii = sorted({k[0] for k in keys})
    thicknesses = sorted({k[1] for k in keys})
    print(f"campaign {cid}: {len(runs)} done runs on a {medium['length']:g} m x {medium['width']:g} m box")
    print(f"the largest box side the lateral check asks [m] over each cell's runs (uN: N runs without a T_imp)")
    print("H/R_m \\ R_b/R_m " + " ".join(f"{r:>7g}" for r in radii))
    for h in thicknesses:
        out = []
        for r in radii:
            v, u = asked.get((r, h), []), without.get((r, h), 0)
            text = (f"{max(v):.0f}" if v else "-") + (f"u{u}" if u else "")
            out.append(f"{text:>7}")
        print(f"{h:>15g} " + " ".join(out))
    passing = sum(1 for v in asked.values() for x in v if x < side)
    print(f"runs the {side:g} m box passes: {passing} of {len(runs)}; without a T_imp: {sum(without.values())}")
    print(f"job wall {wall / 3600:.2f} h; on the boxes each run asks (by area): {grown / 3600:.2f} h "
          f"({grown / wall:.1f} x)" if wall > 0 else "no job wall recorded")


if __name__ == "__main__":
    main()
