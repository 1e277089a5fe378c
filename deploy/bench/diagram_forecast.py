#!/usr/bin/env python3
"""The wall time of an adaptive diagram, from the cost model and a map of its cells' bounce fractions.

The dry run (POST /v1/campaigns?dry_run=true) prices every location of every case from the
store's finished runs; an adaptive case runs only some of them, and how many depends on its bounce
fraction, which no dry run can know. This script asks the dry run of SPEC with every location
(`locations.adaptive` false, PATCH merged), then charges each case its expected locations for the
fraction the map gives it (adaptive_locations.py: the exact law of the daemon's stops) plus one
job's wall for a location already running when the verdict came, and adds the beds' depositions:
slot seconds over the workers.

The map (--map FILE, JSON): {"cells": {"R_b,H": fraction, ...}, "columns": {"R_b": {"mixed":
[H, ...], "bounce_below": H}}, "mixed_fraction": f}. A cell in "cells" takes its fraction; else
its column says it: a thickness in "mixed" takes mixed_fraction (--mixed-fraction overrides), one
below bounce_below bounces (fraction 1), one above does not (0). What the map says of unmeasured
cells is an assumption: the output says which cells it took from where.

  python3 deploy/bench/diagram_forecast.py --data DIR SPEC --map MAP [--patch JSON] [--mixed-fraction F]
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from adaptive_locations import law  # noqa: E402
from campaign_sequence import merged  # noqa: E402
from eta_accuracy import ROOT, call, start_talusd, stop_talusd  # noqa: E402


def key(x):
    return f"{x:g}"


def fraction_of(m, rb, h, mixed_fraction):
    cell = m.get("cells", {}).get(f"{key(rb)},{key(h)}")
    if cell is not None:
        return cell, "measured"
    col = m.get("columns", {}).get(key(rb))
    if col is None:
        sys.exit(f"the map says nothing of R_b {key(rb)} R_m")
    if h in col.get("mixed", []):
        return mixed_fraction, "mixed (assumed)"
    return (1.0 if h < col["bounce_below"] else 0.0), "assumed"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("spec")
    ap.add_argument("--data", help="a kept talusd data directory (campaign_sequence.py --keep)")
    ap.add_argument("--url", help="a running talusd instead of --data")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--map", required=True)
    ap.add_argument("--patch", default="{}", help="JSON merged into the spec")
    ap.add_argument("--mixed-fraction", type=float, help="the fraction of the map's mixed cells")
    ap.add_argument("--confidence", type=float, default=0.95)
    a = ap.parse_args()
    spec = merged(json.load(open(a.spec)), json.loads(a.patch))
    spec = merged(spec, {"locations": {"adaptive": False}})
    m = json.load(open(a.map))
    mixed_fraction = a.mixed_fraction if a.mixed_fraction is not None else m.get("mixed_fraction", 0.5)
    proc = None
    url = a.url
    if not url:
        if not a.data:
            sys.exit("--data or --url")
        stale = os.path.join(a.data, "port")  # the kept run's: talusd writes its own
        if os.path.exists(stale):
            os.remove(stale)
        proc, url = start_talusd(a.build, a.data, os.path.join(a.data, "cache"), a.workers)
    try:
        status, d = call(url + "/v1/campaigns?dry_run=true", spec)
    finally:
        if proc:
            stop_talusd(proc, a.data, True)
    if status != 200:
        sys.exit(f"dry run refused ({status}): {d}")
    N = d["locations"]
    p_cri = spec["criteria"]["p_cri"]
    laws = {}
    slot = 0.0
    full = 0.0
    rows = []
    for c in d["per_case"]:
        f, where = fraction_of(m, c["radius_rm"], c["thickness_rm"], mixed_fraction)
        k = round(f * N)
        if k not in laws:
            laws[k] = law(N, k, p_cri, a.confidence, True)[0]
        runs = min(N, laws[k] + 1)  # + the location running when the verdict came
        job = c["job_wall_seconds"]
        slot += runs * job
        full += N * job
        rows.append((c["radius_rm"], c["thickness_rm"], f, where, runs, job))
    dep = d["total"]["depositions"]["slot_seconds"] or 0.0
    workers = d["workers"]
    print(f"{a.spec} + {a.patch}: {len(rows)} cases of {N} locations, model {d['model']['source']} "
          f"({d['model']['done_jobs']} done jobs), {workers} workers")
    print("R_b  H   fraction  from               locations  job wall [s]")
    for rb, h, f, where, runs, job in sorted(rows):
        print(f"{rb:3g} {h:3g}  {f:8.2f}  {where:17s}  {runs:9.1f}  {job:11.1f}")
    mixed = sum(1 for r in rows if r[3].startswith("mixed"))
    print(f"every location: {full / 3600:.2f} slot-hours of jobs, {(full + dep) / workers / 3600:.2f} h wall "
          f"(the dry run: {d['total']['wall_seconds'] / 3600:.2f} h)")
    print(f"adaptive by the map ({mixed} mixed cells at fraction {mixed_fraction:g}): {slot / 3600:.2f} slot-hours of jobs "
          f"+ {dep / 3600:.2f} of depositions = {(slot + dep) / workers / 3600:.2f} h wall on {workers} workers")


if __name__ == "__main__":
    main()
