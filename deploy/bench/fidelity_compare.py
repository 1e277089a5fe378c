#!/usr/bin/env python3
"""Two campaigns of the same grid, one the reference (full fidelity), one a cheaper candidate:
does the candidate give the same diagram? Reads both from a running talusd and prints, per cell
(R_b, H): the locations done, the bounce fraction and verdict of each, whether the verdicts
agree, and the relative difference of the cell's mean max F_boul; then the summary the 3D
diagram issue asks for (cells with the same verdict, cells with the mean max F_boul within the
tolerance), the locations done in both whose local verdict differs at some alpha_cri of
0, 0.01, ... up to the reference's criteria.alpha_max, and the job wall of each campaign on the
cells in both.
Where the reference ran every location the candidate did and more (a candidate with adaptive
locations stops early), the cell's dF/F is split in two: "subset", the reference's mean over the locations done in both
against its mean over all its own (what running fewer locations moves), and "same locs", the
candidate against the reference over the locations done in both (what the fidelity moves).

    python3 deploy/bench/fidelity_compare.py --url http://127.0.0.1:8080 REF CANDIDATE
                                             [--ref-url URL] [--alpha-cri A] [--p-cri P]
                                             [--tolerance 0.05]

REF and CANDIDATE are campaign ids (c1, c2, ...), both on --url unless the reference is on
another talusd (--ref-url: e.g. a store kept from an earlier run). Cells are matched by (radius_rm,
thickness_rm), so the reference may be a few cells of the candidate's grid (the whole diagram
against some of its cells at full fidelity); a cell undecided in either campaign is listed and
left out of the agreement.
No assertion: it prints figures. Only the Python standard library.
"""
import argparse
import functools
import json
import sys
import urllib.request


def get(url):
    with urllib.request.urlopen(url, timeout=60) as r:
        return json.load(r)


def cells(url, cid, query):
    rows = get(f"{url}/v1/campaigns/{cid}/cases{query}")["cases"]
    return {(r["radius_rm"], r["thickness_rm"]): r for r in rows}


def local_bounce(row, alpha):
    # MODEL.md 5.3 on a location row: t' exists and F^ <= alpha_cri W.
    tp, f, w = row.get("t_prime"), row.get("min_window_force"), row.get("weight")
    return tp is not None and tp >= 0 and f is not None and w is not None and f <= alpha * w


@functools.lru_cache(maxsize=None)
def done_locations(url, cid, case):  # read once per case: location_changes and split both ask
    return {r["location"]: r for r in get(f"{url}/v1/campaigns/{cid}/cases/{case}/locations")["locations"]
            if r["state"] == "done"}


def mean_force(rows, locs):
    v = [rows[k]["max_f_boul"] for k in locs if rows[k].get("max_f_boul") is not None]
    return sum(v) / len(v) if v else None


def location_changes(ref_url, ref_id, url, cand_id, pairs):
    """pairs: (reference case, candidate case) of each cell in both (grids may differ)."""
    alpha_max = get(f"{ref_url}/v1/campaigns/{ref_id}")["normalized"]["criteria"].get("alpha_max", 0.2)
    grid = [0.01 * i for i in range(int(round(alpha_max / 0.01)))] + [alpha_max]
    compared = changed = 0
    for ref_case, cand_case in pairs:
        a, b = done_locations(ref_url, ref_id, ref_case), done_locations(url, cand_id, cand_case)
        for loc in a.keys() & b.keys():
            compared += 1
            changed += any(local_bounce(a[loc], x) != local_bounce(b[loc], x) for x in grid)
    return compared, changed, alpha_max


def split(ref_url, ref_id, ref_case, url, cand_id, cand_case):
    """(subset, same locs) relative differences of the mean max F_boul, or None unless the
    reference ran every location the candidate did and more."""
    a, b = done_locations(ref_url, ref_id, ref_case), done_locations(url, cand_id, cand_case)
    both = a.keys() & b.keys()
    if not both or both != b.keys() or a.keys() == b.keys():
        return None
    whole, common, cand = mean_force(a, a.keys()), mean_force(a, both), mean_force(b, both)
    if not whole or not common or cand is None:
        return None
    return (common - whole) / whole, (cand - common) / common


def job_wall(url, cid, cases=None):
    """Sum of the campaign's job walls [s], over `cases` (case indices) only when given."""
    jobs = get(f"{url}/v1/campaigns/{cid}/jobs")["jobs"]
    return sum(j.get("wall") or 0.0 for j in jobs if cases is None or j["case"] in cases)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--ref-url", help="talusd holding REF (default: --url)")
    ap.add_argument("ref")
    ap.add_argument("candidate")
    ap.add_argument("--alpha-cri", type=float)
    ap.add_argument("--p-cri", type=float)
    ap.add_argument("--tolerance", type=float, default=0.05, help="on the cell's mean max F_boul")
    a = ap.parse_args()
    params = [f"alpha_cri={a.alpha_cri}"] if a.alpha_cri is not None else []
    params += [f"p_cri={a.p_cri}"] if a.p_cri is not None else []
    query = "?" + "&".join(params) if params else ""
    ref_url = a.ref_url or a.url
    ref, cand = cells(ref_url, a.ref, query), cells(a.url, a.candidate, query)
    print(f"{'R_b/R_m':>7} {'H/R_m':>5}  {'ref n':>5} {'frac':>5} {'verdict':>9}  {'cand n':>6} {'frac':>5} "
          f"{'verdict':>9}  same  {'dF/F':>7}  {'subset':>7} {'same locs':>9}")
    same = decided = within = compared = 0
    worst = 0.0
    worst_parts = None
    for key in sorted(ref):
        r, c = ref[key], cand.get(key)
        if c is None:
            continue
        rv, cv = r["verdict"], c["verdict"]
        agree = ""
        if rv is not None and cv is not None:
            decided += 1
            same += rv == cv
            agree = "yes" if rv == cv else "NO"
        fr, fc = r["metrics"]["max_f_boul"].get("mean"), c["metrics"]["max_f_boul"].get("mean")
        diff = ""
        if fr and fc is not None:
            d = (fc - fr) / fr
            compared += 1
            within += abs(d) <= a.tolerance
            worst = max(worst, abs(d))
            diff = f"{100 * d:+6.2f}%"
            parts = split(ref_url, a.ref, r["case"], a.url, a.candidate, c["case"])
            if parts:
                diff += f"  {100 * parts[0]:+6.2f}% {100 * parts[1]:+8.2f}%"
                worst_parts = [max(w, abs(x)) for w, x in zip(worst_parts or (0.0, 0.0), parts)]

        def frac(x):
            return "-" if x["fraction"] is None else f"{x['fraction']:.2f}"

        print(f"{key[0]:>7g} {key[1]:>5g}  {r['done']:>5} {frac(r):>5} {str(rv):>9}  {c['done']:>6} {frac(c):>5} "
              f"{str(cv):>9}  {agree:>4}  {diff:>7}")
    print(f"same verdict: {same} of {decided} cells decided in both"
          + (f" ({100 * same / decided:.1f} %)" if decided else ""))
    print(f"mean max F_boul within {100 * a.tolerance:g} %: {within} of {compared} cells; worst {100 * worst:.2f} %")
    if worst_parts:
        print(f"  of which, worst over the cells the candidate ran on fewer locations: {100 * worst_parts[0]:.2f} % from the subset, "
              f"{100 * worst_parts[1]:.2f} % from the fidelity on the same locations")
    n, changed, alpha_max = location_changes(ref_url, a.ref, a.url, a.candidate,
                                             sorted((ref[k]["case"], cand[k]["case"]) for k in ref if k in cand))
    print(f"locations done in both with a local verdict changed at some alpha_cri in [0, {alpha_max:g}]: "
          f"{changed} of {n}")
    # On the cells in both: a reference of a few cells against a whole grid compares like with like.
    shared = [k for k in ref if k in cand]
    wr = job_wall(ref_url, a.ref, {ref[k]["case"] for k in shared})
    wc = job_wall(a.url, a.candidate, {cand[k]["case"] for k in shared})
    print(f"job wall on the {len(shared)} cells in both: reference {wr:.0f} s, candidate {wc:.0f} s"
          + (f" ({wc / wr:.2f} of it)" if wr else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
