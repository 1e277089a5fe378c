#!/usr/bin/env python3
"""What holding each cell's mean max F_boul within a tolerance would add to a run of an adaptive
diagram, from the run's own store.

    python3 deploy/bench/mean_tolerance_forecast.py DATA_DIR [CAMPAIGN] [--tolerance 0.05]
                                                    [--confidence 0.95] [--workers 2]
                                                    [--reference REF [--off 0.05]]

An adaptive case without locations.mean_tolerance stops on its verdict alone; with it, it also
waits until the t interval of its mean max F_boul (finite-population corrected: the mean over all
N locations is the target) is within the tolerance of the mean, as the daemon's queue does
(orchestrator/queue.cpp). For each cell of CAMPAIGN (default the newest) this takes the forces of
the locations its run did, their mean and s, and the relative half-width now; then the fewest
locations n at which that half-width, with the same s / mean, falls within the tolerance (at
most N), the extra jobs n - done, and their wall at the cell's mean job wall. The sum over the
cells, over --workers slots, is what the tolerance would add to the run's wall (a forecast: the
spread of the locations to come is taken as that of those done). Cells still running are
counted apart (--as-of-now: as if they stopped at what they have done).

--reference REF replays the stop instead, on a reference campaign of the same locations that ran
every one of them (fidelity_compare.py's full-fidelity reference, e.g. some cells of the diagram):
for each cell done in both, the reference's forces on CAMPAIGN's done locations against the
reference's mean over all N (what the verdict's stop moved the mean), then the same locations
plus the next ones in CAMPAIGN's space-filling order (the queue's rank) until the half-width of
the reference's forces on them is within the tolerance (where the tolerance's stop would have
been, taken on the reference's runs), and what that moves; it counts the cells whose mean moved
more than --off (default the tolerance) at each stop. It measures the stop, not the
fidelity: fidelity_compare.py's "same locs" column is the rest of a cell's error.
Reads DATA_DIR/talus.db read-only (safe beside a running talusd). No assertion: it prints
figures. Only the Python standard library.
"""
import argparse
import collections
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from campaign_wall import read_store  # noqa: E402
from diagram_forecast import mean_half_width, t_quantile  # noqa: E402


def locations_needed(cv, done, population, tolerance, confidence):
    """The fewest n >= done at which a mean over n of the N = population locations, their s / mean
    `cv`, has its relative half-width within `tolerance` (mean_half_width's formula); N when none
    below does."""
    for n in range(max(done, 2), population):
        w = t_quantile((1 + confidence) / 2, n - 1) * cv / math.sqrt(n) * math.sqrt((population - n) / (population - 1))
        if w <= tolerance:
            return n
    return population


def cells_of(db, campaign):
    """{(R_b, H): the case's forces {location: max F_boul of a done run}, its locations' ranks (the
    queue's space-filling order), its done runs' walls, its jobs queued or running, all its jobs}."""
    out = {}
    for idx, rb, h in db.execute("SELECT idx, radius_rm, thickness_rm FROM cases WHERE campaign = ?", (campaign,)):
        out[idx] = {"key": (rb, h), "forces": {}, "rank": {}, "walls": [], "pending": 0, "total": 0}
    for idx, loc, rank, state, f, w in db.execute(
            "SELECT j.case_idx, j.location, j.rank, j.state, json_extract(r.metrics, '$.max_f_boul'), j.wall "
            "FROM jobs j LEFT JOIN results r ON r.job = j.id WHERE j.campaign = ?", (campaign,)):
        c = out[idx]
        c["total"] += 1
        c["rank"][loc] = rank
        if state == "done" and f is not None:
            c["forces"][loc] = f
            c["walls"].append(w or 0.0)
        c["pending"] += state in ("queued", "running")
    return {c["key"]: c for c in out.values()}


def replay(db, cid, ref, tolerance, confidence, workers, off):
    """The --reference mode (module docstring)."""
    cand, reference = cells_of(db, cid), cells_of(db, ref)
    print(f"campaign {cid} against reference {ref}: each cell's mean max F_boul over locations, the "
          f"reference's runs on both sides; tolerance {100 * tolerance:g} % at {confidence:g}")
    print(f"{'R_b/R_m':>7} {'H/R_m':>5} {'N':>3} {'done':>4} {'dF/F':>7} {'tol. stop':>9} {'dF/F':>7} "
          f"{'half-width':>10} {'extra wall':>10}")
    beyond_verdict = beyond_tolerance = compared = extra_jobs = 0
    extra_wall = 0.0
    for key in sorted(set(cand) & set(reference)):
        c, r = cand[key], reference[key]
        N = r["total"]
        if r["pending"] or len(r["forces"]) < N or c["pending"] or not c["forces"]:
            print(f"{key[0]:>7g} {key[1]:>5g}  left out: a campaign still running or a reference location not done")
            continue
        full = sum(r["forces"].values()) / N
        run = [loc for loc in c["forces"] if loc in r["forces"]]
        rest = sorted((loc for loc in r["forces"] if loc not in c["forces"]), key=lambda loc: c["rank"].get(loc, 0))
        at_verdict = sum(r["forces"][loc] for loc in run) / len(run) / full - 1
        held = list(run)
        while mean_half_width([r["forces"][loc] for loc in held], N, confidence) > tolerance and rest:
            held.append(rest.pop(0))
        at_tolerance = sum(r["forces"][loc] for loc in held) / len(held) / full - 1
        w = mean_half_width([r["forces"][loc] for loc in held], N, confidence)
        wall = (len(held) - len(run)) * sum(c["walls"]) / len(c["walls"])
        compared += 1
        beyond_verdict += abs(at_verdict) > off
        beyond_tolerance += abs(at_tolerance) > off
        extra_jobs += len(held) - len(run)
        extra_wall += wall
        print(f"{key[0]:>7g} {key[1]:>5g} {N:>3} {len(run):>4} {100 * at_verdict:>+6.2f}% {len(held):>9} "
              f"{100 * at_tolerance:>+6.2f}% {100 * w:>9.2f}% {wall:>9.0f}s")
    print(f"cells {compared}: beyond {100 * off:g} % at the verdict's stop {beyond_verdict}, at the "
          f"tolerance's stop {beyond_tolerance}; the tolerance adds {extra_jobs} jobs, {extra_wall / 3600:.2f} h of "
          f"job wall (the candidate's mean job wall per cell), about {extra_wall / workers / 3600:.2f} h on {workers} slots")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data_dir")
    ap.add_argument("campaign", nargs="?")
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--confidence", type=float, default=0.95)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--as-of-now", action="store_true",
                    help="count the cells still running too, as if they stopped at what they have done")
    ap.add_argument("--reference", help="replay the stop on this campaign's runs of every location")
    ap.add_argument("--off", type=float, help="with --reference: the error counted beyond (default --tolerance)")
    a = ap.parse_args()
    db, (cid,) = read_store(a.data_dir, a.campaign)
    if a.reference:
        return replay(db, cid, a.reference, a.tolerance, a.confidence, a.workers,
                      a.tolerance if a.off is None else a.off)
    cells = cells_of(db, cid)
    for c in cells.values():
        c["forces"] = list(c["forces"].values())
    states = collections.Counter()
    extra_jobs = extra_wall = 0.0
    print(f"campaign {cid}: mean max F_boul within {100 * a.tolerance:g} % at {a.confidence:g} "
          "(t interval, finite-population corrected)")
    print(f"{'R_b/R_m':>7} {'H/R_m':>5} {'done':>4} {'N':>3} {'s/mean':>7} {'half-width':>10} {'needs':>5} "
          f"{'extra':>5} {'extra wall':>10}")
    for idx in sorted(cells):
        c = cells[idx]
        n, N = len(c["forces"]), c["total"]  # a case has a job for each of its locations, run or not
        if n == 0:
            states["no done location"] += 1
            continue
        m = sum(c["forces"]) / n
        cv = math.sqrt(sum((v - m) ** 2 for v in c["forces"]) / (n - 1)) / m if n > 1 and m else math.nan
        w = mean_half_width(c["forces"], N, a.confidence)
        if c["pending"] and not a.as_of_now:
            states["still running (not counted)"] += 1
            continue
        need = n if w <= a.tolerance else locations_needed(cv, n, N, a.tolerance, a.confidence)
        states["within now" if need == n else "needs more"] += 1
        extra = need - n
        wall = extra * (sum(c["walls"]) / n)
        extra_jobs += extra
        extra_wall += wall
        print(f"{c['key'][0]:>7g} {c['key'][1]:>5g} {n:>4} {N:>3} {cv:>7.3f} {100 * w:>9.2f}% {need:>5} {extra:>5} "
              f"{wall:>9.0f}s")
    print("cells: " + ", ".join(f"{k} {v}" for k, v in sorted(states.items())))
    print(f"extra jobs {extra_jobs:.0f}, {extra_wall / 3600:.2f} h of job wall, about "
          f"{extra_wall / a.workers / 3600:.2f} h of wall on {a.workers} slots")


if __name__ == "__main__":
    main()
