#!/usr/bin/env python3
"""The wall time of an adaptive diagram, from the cost model and a map of its cells' bounce fractions.

The dry run (POST /v1/campaigns?dry_run=true) prices every location of every case from the
store's finished runs; an adaptive case runs only some of them, and how many depends on its bounce
fraction, which no dry run can know. This script asks the dry run of SPEC with every location
(`locations.adaptive` false, PATCH merged), then charges each case its expected locations for the
fraction the map gives it (adaptive_locations.py: the exact law of the daemon's stops) plus one
job's wall for a location already running when the verdict came, and adds the beds' depositions:
slot seconds over the workers.

The dry run prices a new case's simulated fraction of the duration (early stop) at the store's runs
of the nearest boulder radius whatever they gave; a run that bounces ends soon after its rebound, one
that does not rocks in its crater until the rest rule holds. So each case's engine time (its job wall
less the per-job overhead) is scaled here from the dry run's fraction to the mix its map fraction m
says: m x the mean simulated fraction of the store's bouncing runs + (1 - m) x that of its
non-bouncing runs, each of the nearest radius that has such runs (by ratio), at the spec's
time-step factor when the store has runs of it (--no-outcome: the dry run's fraction as it is).

The map (--map FILE, JSON): {"cells": {"R_b,H": fraction, ...}, "columns": {"R_b": {"mixed":
[H, ...], "bounce_below": H}}, "mixed_fraction": f}. A cell in "cells" takes its fraction; else
its column says it: a thickness in "mixed" takes mixed_fraction (--mixed-fraction overrides), one
below bounce_below bounces (fraction 1), one above does not (0). What the map says of unmeasured
cells is an assumption: the output says which cells it took from where.

  python3 deploy/bench/diagram_forecast.py --data DIR SPEC --map MAP [--patch JSON] [--mixed-fraction F]
"""
import argparse
import json
import math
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


def store_runs(url):
    """(time-step factor, bounced, R_b / R_m, simulated fraction of the duration) of the store's done
    campaign jobs with early stop."""
    runs = []
    for c in call(url + "/v1/campaigns")[1]["campaigns"]:
        if c.get("kind") != "campaign":
            continue
        cid = c["id"]
        for case in call(f"{url}/v1/campaigns/{cid}/cases")[1]["cases"]:
            for loc in call(f"{url}/v1/campaigns/{cid}/cases/{case['case']}/locations")[1]["locations"]:
                if loc["state"] != "done" or loc.get("bounced") is None:
                    continue
                job = call(f"{url}/v1/jobs/{loc['id']}")[1]
                run, duration = job.get("run") or {}, job["scene"]["run"]["duration"]
                if run.get("simulated") is None or not job["scene"]["fidelity"].get("early_stop"):
                    continue
                runs.append((run.get("time_step_factor"), loc["bounced"], case["radius_rm"],
                             run["simulated"] / duration))
    return runs


def by_outcome(runs, factor):
    """{(bounced, R_b / R_m): [simulated fractions]}, of the runs at time-step factor `factor` alone
    when there are any."""
    if any(f == factor for f, *_ in runs):
        runs = [r for r in runs if r[0] == factor]
    out = {}
    for _, bounced, rb, x in runs:
        out.setdefault((bounced, rb), []).append(x)
    return out


def nearest(fractions, bounced, rb):
    keys = [k for k in fractions if k[0] == bounced]
    if not keys:
        return None
    k = min(keys, key=lambda k: (abs(math.log(k[1] / rb)), k[1]))
    v = fractions[k]
    return sum(v) / len(v), k[1]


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
    ap.add_argument("--no-outcome", action="store_true", help="keep the dry run's simulated fraction per case")
    ap.add_argument("--also", action="append", default=[],
                    help="another kept data directory whose done runs count in the fractions by outcome")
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
    factor = spec["fidelity"].get("time_step_factor")
    try:
        status, d = call(url + "/v1/campaigns?dry_run=true", spec)
        runs = [] if a.no_outcome else store_runs(url)
    finally:
        if proc:
            stop_talusd(proc, a.data, True)
    for other in [] if a.no_outcome else a.also:
        stale = os.path.join(other, "port")
        if os.path.exists(stale):
            os.remove(stale)
        proc, other_url = start_talusd(a.build, other, os.path.join(other, "cache"), 1)  # a finished store: nothing to run
        try:
            runs += store_runs(other_url)
        finally:
            stop_talusd(proc, other, True)
    fractions = by_outcome(runs, factor)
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
        b, nb = nearest(fractions, True, c["radius_rm"]), nearest(fractions, False, c["radius_rm"])
        if b and nb and c["fraction"]:
            mix = f * b[0] + (1 - f) * nb[0]
            job = c["job_overhead_seconds"] + (job - c["job_overhead_seconds"]) * mix / c["fraction"]
        slot += runs * job
        full += N * job
        rows.append((c["radius_rm"], c["thickness_rm"], f, where, runs, job))
    dep = d["total"]["depositions"]["slot_seconds"] or 0.0
    workers = d["workers"]
    print(f"{a.spec} + {a.patch}: {len(rows)} cases of {N} locations, model {d['model']['source']} "
          f"({d['model']['done_jobs']} done jobs), {workers} workers")
    if fractions:
        print("simulated fraction of the duration, the store's runs by outcome (n):",
              ", ".join(f"R_b {rb:g} {'bounce' if bo else 'no bounce'} {sum(v) / len(v):.3f} ({len(v)})"
                        for (bo, rb), v in sorted(fractions.items(), key=lambda kv: (kv[0][1], kv[0][0]))))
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
