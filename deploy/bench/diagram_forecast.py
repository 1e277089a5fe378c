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

The sum over slots ignores the order of the work: the daemon claims every case's first location
before any case's second (a case's next location is rarely running when its verdict comes), a
worker does not take a job on a bed another worker is depositing, and the last cases left, the
mixed ones, may run on one worker while the other waits. So the script also plays the campaign
through the claim order of orchestrator/queue.h (--seeds S times, each case's bouncing locations
at random places of its order, stopped as the daemon stops it: significant or settled), with
every bed of the grid deposited on its first claim except those the pilot deposits (--pilot-beds,
default the thinnest and the thickest layer), and prints the wall of each play.

The cell's mean max F_boul over the locations an adaptive case runs is not the mean over all N:
the play draws each case's N forces from a normal law with the spread s / mean of the store's
cases of the nearest radius and counts the cells more than 5 % off the mean over all N; with
--mean-tolerance T each case also waits, as the daemon's locations.mean_tolerance T makes it,
until the t interval of its mean (finite-population corrected) is within T.

  python3 deploy/bench/diagram_forecast.py --data DIR SPEC --map MAP [--patch JSON] [--mixed-fraction F]
                                           [--seeds S] [--pilot-beds H,H] [--mean-tolerance T]
"""
import argparse
import contextlib
import functools
import heapq
import json
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from adaptive_locations import decided, law, look_level  # noqa: E402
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


@contextlib.contextmanager
def kept_store(build, data, workers, url=None):
    """The URL of a talusd serving the kept data directory (or `url` as it is), stopped after."""
    if url:
        yield url
        return
    stale = os.path.join(data, "port")  # the kept run's: talusd writes its own
    if os.path.exists(stale):
        os.remove(stale)
    proc, url = start_talusd(build, data, os.path.join(data, "cache"), workers)
    try:
        yield url
    finally:
        stop_talusd(proc, data, True)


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


def nearest_radius(radii, rb):
    """The radius of `radii` nearest rb by ratio (ties: the smaller), as the cost model takes it."""
    return min(radii, key=lambda r: (abs(math.log(r / rb)), r))


def nearest(fractions, bounced, rb):
    radii = [k[1] for k in fractions if k[0] == bounced]
    if not radii:
        return None
    v = fractions[bounced, nearest_radius(radii, rb)]
    return sum(v) / len(v)


def store_spreads(url):
    """(R_b / R_m, s / mean of max F_boul over the case's locations) of the store's campaign cases
    with 4 or more done locations."""
    out = []
    for c in call(url + "/v1/campaigns")[1]["campaigns"]:
        if c.get("kind") != "campaign":
            continue
        for case in call(f"{url}/v1/campaigns/{c['id']}/cases")[1]["cases"]:
            f = case["metrics"]["max_f_boul"]
            if (f.get("n") or 0) >= 4 and f.get("s") is not None and f.get("mean"):
                out.append((case["radius_rm"], f["s"] / f["mean"]))
    return out


@functools.lru_cache(maxsize=None)
def t_quantile(p, k):
    """The p quantile (p > 0.5) of Student's t with k degrees of freedom: bisection on its CDF,
    the density integrated by Simpson's rule (the standard library has no t distribution)."""
    c = math.exp(math.lgamma((k + 1) / 2) - math.lgamma(k / 2)) / math.sqrt(k * math.pi)

    def cdf(x):
        n = 400
        h = x / n
        f = [c * (1 + (i * h) ** 2 / k) ** (-(k + 1) / 2) for i in range(n + 1)]
        return 0.5 + h / 3 * (f[0] + f[-1] + 4 * sum(f[1:-1:2]) + 2 * sum(f[2:-1:2]))

    lo, hi = 0.0, 64.0
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if cdf(mid) < p else (lo, mid)
    return (lo + hi) / 2


def mean_half_width(values, population, confidence):
    """The relative half-width of the t interval of the mean of `values`, drawn without replacement
    from `population`, for the mean of all of them (orchestrator/stats.h mean_relative_half_width)."""
    n = len(values)
    if n == population:
        return 0.0
    m = sum(values) / n if n else 0.0
    if n < 2 or m == 0:
        return math.inf
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return t_quantile((1 + confidence) / 2, n - 1) * sd / math.sqrt(n) * math.sqrt((population - n) / (population - 1)) / abs(m)


def play(cases, N, p_cri, level, workers, deposition, seed, tolerance=None, confidence=0.95, off=0.05):
    """One play of the campaign through the daemon's claim order: the wall [s], the jobs run and the
    cells whose mean max F_boul over the locations run is more than `off` from the mean over all N.
    cases: [(sample, job wall [s], bouncing locations m, s / mean of max F_boul)] in case order;
    deposition: {sample: s}; tolerance: locations.mean_tolerance (None: the verdict alone)."""
    rng = random.Random(seed)
    outcomes, forces = [], []
    for _, _, m, cv in cases:
        order = [True] * m + [False] * (N - m)
        rng.shuffle(order)
        outcomes.append(order)
        forces.append([rng.gauss(1.0, cv) for _ in range(N)])
    claimed = [0] * len(cases)   # locations claimed, in rank order
    done = [[0, 0] for _ in cases]  # done, bounced
    closed = [False] * len(cases)
    ready = {s: 0.0 for s in {c[0] for c in cases} if s not in deposition}  # bed -> time it is ready
    preparing = {}               # bed -> (worker, ready at)
    held = [None] * workers      # each worker's last bed
    running = [None] * workers   # each worker's job: (case, bed)
    events = []                  # (time, worker ending a job, or -1: a deposition ends)
    now, jobs = 0.0, 0
    idle = set(range(workers))
    while True:
        for bed in [b for b, (_, t) in preparing.items() if t <= now]:
            del preparing[bed]
        for w in sorted(idle):
            busy = {r[1] for k, r in enumerate(running) if r and k != w} | \
                   {b for b, (k, _) in preparing.items() if k != w}
            best = None
            for i, (bed, wall, _, _) in enumerate(cases):
                if closed[i] or claimed[i] >= N:
                    continue
                if bed in preparing and preparing[bed][0] != w:
                    continue  # another worker deposits it: not claimed
                key = (bed in busy, claimed[i], bed != held[w], i)
                if best is None or key < best[0]:
                    best = (key, i)
            if best is None:
                continue
            i = best[1]
            bed, wall, _, _ = cases[i]
            claimed[i] += 1
            start = now
            if bed not in ready:
                start = now + deposition[bed]
                preparing[bed] = (w, start)
                ready[bed] = start
                heapq.heappush(events, (start, -1))
            running[w] = (i, bed)
            held[w] = bed
            idle.discard(w)
            heapq.heappush(events, (start + wall, w))
        if not events:
            far = sum(abs(sum(f[:d[0]]) / d[0] - sum(f) / N) > off * abs(sum(f) / N)
                      for f, d in zip(forces, done) if d[0])
            return now, jobs, far
        now, w = heapq.heappop(events)
        if w < 0:
            continue
        idle.add(w)
        i, _ = running[w]
        running[w] = None
        jobs += 1
        if closed[i]:
            continue  # a location claimed before its case's verdict came: it still runs
        d = done[i]
        d[1] += outcomes[i][d[0]]
        d[0] += 1
        if d[0] == N:
            closed[i] = True
        elif decided(d[1], d[0], level, p_cri, N) is not None:
            closed[i] = tolerance is None or mean_half_width(forces[i][:d[0]], N, confidence) <= tolerance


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
    ap.add_argument("--seeds", type=int, default=10, help="plays of the campaign through the claim order")
    ap.add_argument("--mean-tolerance", type=float,
                    help="play the campaign with locations.mean_tolerance T: each case also waits until its "
                         "mean max F_boul is within T of the mean over all its locations, at --confidence")
    ap.add_argument("--pilot-beds", help="thicknesses [R_m] whose beds the pilot deposits (default: the grid's "
                                         "thinnest and thickest)")
    ap.add_argument("--also", action="append", default=[],
                    help="another kept data directory whose done runs count in the fractions by outcome")
    a = ap.parse_args()
    spec = merged(json.load(open(a.spec)), json.loads(a.patch))
    spec = merged(spec, {"locations": {"adaptive": False}})
    m = json.load(open(a.map))
    mixed_fraction = a.mixed_fraction if a.mixed_fraction is not None else m.get("mixed_fraction", 0.5)
    if not a.url and not a.data:
        sys.exit("--data or --url")
    factor = spec["fidelity"].get("time_step_factor")
    runs, spreads = [], []
    with kept_store(a.build, a.data, a.workers, a.url) as url:
        status, d = call(url + "/v1/campaigns?dry_run=true", spec)
        runs += [] if a.no_outcome else store_runs(url)
        spreads += store_spreads(url)
    for other in a.also:
        with kept_store(a.build, other, 1) as url:  # a finished store: nothing to run
            runs += [] if a.no_outcome else store_runs(url)
            spreads += store_spreads(url)
    fractions = by_outcome(runs, factor)
    if status != 200:
        sys.exit(f"dry run refused ({status}): {d}")
    N = d["locations"]
    p_cri = spec["criteria"]["p_cri"]
    laws = {}
    played = []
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
            mix = f * b + (1 - f) * nb
            job = c["job_overhead_seconds"] + (job - c["job_overhead_seconds"]) * mix / c["fraction"]
        slot += runs * job
        full += N * job
        rows.append((c["radius_rm"], c["thickness_rm"], f, where, runs, job))
        played.append((c["sample"], job, k, c["thickness_rm"], c["grains"]))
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
    # Depositions in the play: every bed of the grid but the pilot's, at the store's seconds per grain.
    per_grain = [x["slot_seconds"] / g for x in d["total"]["depositions"]["samples"]
                 for g in [next(c[4] for c in played if c[0] == x["sample"])]]
    per_grain = sum(per_grain) / len(per_grain) if per_grain else None
    hs = sorted({c[3] for c in played})
    pilot = {float(h) for h in a.pilot_beds.split(",")} if a.pilot_beds else {hs[0], hs[-1]}
    deposition = {}
    for bed, _, _, h, grains in played:
        if h not in pilot:
            if per_grain is None:
                sys.exit("the dry run deposits no bed: its seconds per grain are unknown (--pilot-beds)")
            deposition[bed] = per_grain * grains
    level = look_level(N, p_cri, a.confidence)
    # The spread of max F_boul over a case's locations, by radius: the play draws each case's
    # forces from it, to see how far the mean over the locations run falls from the mean over all N.
    by_radius = {}
    for rb, cv in spreads:
        by_radius.setdefault(rb, []).append(cv)
    if not by_radius:
        sys.exit("no case of the store has 4 done locations: the spread of max F_boul is unknown")
    print("s / mean of max F_boul over a case's locations, by radius (cases): "
          + ", ".join(f"R_b {rb:g} {sum(v) / len(v):.3f} ({len(v)})" for rb, v in sorted(by_radius.items())))
    spread = []
    for c in d["per_case"]:
        rb = nearest_radius(by_radius, c["radius_rm"])
        spread.append(sum(by_radius[rb]) / len(by_radius[rb]))
    plays = [play([(c[0], c[1], c[2], cv) for c, cv in zip(played, spread)], N, p_cri, level, workers, deposition,
                  seed, a.mean_tolerance, a.confidence) for seed in range(a.seeds)]
    rule = (f"each case also waiting for its mean max F_boul within {100 * a.mean_tolerance:g} % at {a.confidence:g}"
            if a.mean_tolerance else "each case stopped by its verdict alone")
    print(f"played through the claim order ({a.seeds} plays, {rule}; {len(deposition)} beds deposited at "
          f"{(per_grain or 0) * 1e3:.2f} ms per grain, not the pilot's on H {', '.join(f'{h:g}' for h in sorted(pilot))}): "
          f"wall {min(p[0] for p in plays) / 3600:.2f}-{max(p[0] for p in plays) / 3600:.2f} h, "
          f"mean {sum(p[0] for p in plays) / len(plays) / 3600:.2f} h; jobs run {min(p[1] for p in plays)}-"
          f"{max(p[1] for p in plays)}; cells whose mean max F_boul is more than 5 % off the mean over all {N} "
          f"locations: {min(p[2] for p in plays)}-{max(p[2] for p in plays)}, "
          f"mean {sum(p[2] for p in plays) / len(plays):.1f} of {len(played)}")


if __name__ == "__main__":
    main()
