#!/usr/bin/env python3
"""Full-fidelity references of some cells of the bundled 3D diagram, queued on a running talusd
once a campaign (the diagram itself) is over, so that they neither share its workers nor move its
wall; then compared with it by fidelity_compare.py.

    python3 deploy/bench/diagram_references.py --url http://127.0.0.1:8093 [--after c1]
                                               [--spec FILE] [--dry-run] [--only NAME ...]
                                               [--candidate MEAN_TOLERANCE ...]

Each reference is the bundled spec (--spec, default schemas/examples/campaigns/
campaign-3d-diagram.json) on a few of its cells with every location run (locations.adaptive
false) and the pilot's reference fidelity pinned (f 0.2, early stop, fixed box): the cells of
REFERENCES below: the small boulders on every bed (d: cheap cells whose max F_boul spreads most
over the locations, where an adaptive stop at 9 locations moves the cell's mean most) and the
cells of the README's table of cells run both ways (a-c). --after waits for that campaign
to leave queued, piloting and running (polling every minute) before submitting; --dry-run
prints each reference's dry run (jobs, core-hours, its hash) and submits nothing. Prints each
submitted campaign's id and the fidelity_compare.py command to run once it is over.
--candidate T ... also queues, after each reference, the bundled spec on the same cells as the
whole diagram runs them (adaptive, the fidelity its pilot chose pinned: f 0.4, early stop, fixed
box) with locations.mean_tolerance T (0: none), one campaign per T: a few cells at both fidelities without the whole
diagram (e: the small boulders on the three thinnest beds, whose beds deposit fastest; f, g: on
the next two, and two more).
No assertion: it prints figures. Only the Python standard library.
"""
import argparse
import json
import os
import sys
import time

from campaign_sequence import merged
from eta_accuracy import ROOT, call

# name suffix -> grid: 24 distinct cells.
REFERENCES = {
    "d": {"boulder_radius_rm": [1, 2], "thickness_rm": [10, 15, 20, 25, 30, 35, 40, 45, 50]},
    "b": {"boulder_radius_rm": [8], "thickness_rm": [15]},
    "c": {"boulder_radius_rm": [5, 6, 7], "thickness_rm": [20]},
    "a": {"boulder_radius_rm": [1, 8], "thickness_rm": [10, 25]},
    "e": {"boulder_radius_rm": [1, 2], "thickness_rm": [10, 15, 20]},
    "f": {"boulder_radius_rm": [1, 2], "thickness_rm": [25, 30]},
    "g": {"boulder_radius_rm": [1, 2], "thickness_rm": [35, 40]},
}  # submitted in this order: the most cells an hour first, then the mixed cells
# MODEL.md's full fidelity as the pilot's reference runs it.
REFERENCE_FIDELITY = {"time_step_factor": 0.2, "early_stop": True, "domain": "fixed"}
# What the whole diagram's pilot chose (README "The second run, to its end").
CHOSEN_FIDELITY = {"time_step_factor": 0.4, "early_stop": True, "domain": "fixed"}


def reference_spec(bundled, suffix, grid):
    # fidelity replaced whole: merged in, the bundled mode auto would stay.
    spec = merged(bundled, {"name": f"{bundled['name']}-reference-{suffix}", "grid": grid,
                            "locations": {"adaptive": False}})
    spec["locations"].pop("mean_tolerance", None)  # every location runs: no stop to hold
    spec["fidelity"] = dict(REFERENCE_FIDELITY)
    return spec


def candidate_spec(bundled, suffix, grid, tolerance):
    locations = {"adaptive": True}
    if tolerance > 0:
        locations["mean_tolerance"] = tolerance
    spec = merged(bundled, {"name": f"{bundled['name']}-candidate-{suffix}-mt{tolerance:g}", "grid": grid,
                            "locations": locations})
    if tolerance <= 0:
        spec["locations"].pop("mean_tolerance", None)
    spec["fidelity"] = dict(CHOSEN_FIDELITY)
    return spec


def wait_over(url, cid):
    while True:
        try:
            code, body = call(f"{url}/v1/campaigns/{cid}")
        except OSError:  # talusd stopped for a while (a build, a test run): wait on
            code, body = None, {}
        if code == 200 and body.get("state") not in ("queued", "piloting", "running"):
            return body.get("state")
        time.sleep(60)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", required=True)
    ap.add_argument("--after", help="campaign id to wait for")
    ap.add_argument("--spec", default=os.path.join(ROOT, "schemas/examples/campaigns/campaign-3d-diagram.json"))
    ap.add_argument("--dry-run", action="store_true")
    ap.add_argument("--only", nargs="*", choices=sorted(REFERENCES))
    ap.add_argument("--candidate", type=float, nargs="+", metavar="MEAN_TOLERANCE",
                    help="also queue the bundled spec on each reference's cells at the pilot's choice")
    a = ap.parse_args()
    with open(a.spec) as f:
        bundled = json.load(f)
    names = a.only or list(REFERENCES)
    if a.after and not a.dry_run:
        print(f"{a.after}: {wait_over(a.url, a.after)}", flush=True)
    specs = []
    for suffix in names:
        specs.append(reference_spec(bundled, suffix, REFERENCES[suffix]))
        for tolerance in a.candidate or []:
            specs.append(candidate_spec(bundled, suffix, REFERENCES[suffix], tolerance))
    references = {}
    for spec in specs:
        if a.dry_run:
            code, d = call(f"{a.url}/v1/campaigns?dry_run=true", spec)
            if code != 200:
                sys.exit(f"{spec['name']}: {code} {d}")
            core_h = sum(c["core_hours"] for c in d["per_case"])
            print(f"{spec['name']}: {d['cases']} cells, {d['jobs']} jobs, {core_h:.2f} core-h, hash {d['hash']}")
            continue
        code, d = call(f"{a.url}/v1/campaigns", spec)
        if code not in (200, 201, 202):
            sys.exit(f"{spec['name']}: {code} {d}")
        cid = d["id"]
        if "-reference-" in spec["name"]:
            references[spec["name"].split("-reference-")[1]] = cid
            if a.candidate is not None:  # compared with its candidate, submitted next
                print(f"{spec['name']}: {cid}", flush=True)
                continue
            ref, against = cid, a.after or "CANDIDATE"
        else:
            ref, against = references[spec["name"].split("-candidate-")[1].split("-mt")[0]], cid
        print(f"{spec['name']}: {cid}; then python3 deploy/bench/fidelity_compare.py --url {a.url} {ref} {against}",
              flush=True)


if __name__ == "__main__":
    main()
