#!/usr/bin/env python3
"""The main job's client: submit a campaign to talusd, show its progress, print its diagram.

    deploy/main_job.py --url http://127.0.0.1:8080 --campaign schemas/examples/campaigns/campaign-2d-tiny.json --out var

Only the Python standard library; talks to the /v1 API of SERVICE.md.
"""
import argparse
import json
import os
import sys
import time
import urllib.error
import urllib.request


def call(url, method="GET", body=None, token=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def bar(fraction, width=32):
    full = int(round(fraction * width))
    return "[" + "#" * full + "-" * (width - full) + "]"


def clock(seconds):
    if seconds is None:
        return "--:--"
    seconds = int(seconds)
    return f"{seconds // 60:02d}:{seconds % 60:02d}" if seconds < 3600 else f"{seconds // 3600}h{seconds % 3600 // 60:02d}"


def text_diagram(d):
    """R_b/R_m across, H/R_m down (thick layers on top): B bounce, . no bounce, ? not decided;
    ! after a mark: jobs of that case are outside the model's validity (overlap, lateral walls);
    ~~ marks the boundary where bouncing (thinner) gives way to no bouncing (thicker)."""
    radii, heights = d["radii_rm"], sorted(d["thicknesses_rm"], reverse=True)
    cell = {(c["radius_rm"], c["thickness_rm"]): c for c in d["cases"]}
    edge = {p["radius_rm"]: p for p in d.get("boundary", [])}
    crit = d["criteria"]
    lines = [f"bouncing occurrence diagram (alpha_cri = {crit['alpha_cri']}, P_cri = {crit['p_cri']})",
             "  B bounce   . no bounce   ? not decided yet   ! outside validity   ~~ boundary",
             "H/R_m \\ R_b/R_m " + "".join(f"{r:>4g} " for r in radii)]
    for k, h in enumerate(heights):
        row = f"{h:>15g} "
        for r in radii:
            c = cell.get((r, h))
            verdict = c.get("verdict") if c else None
            mark = 'B' if verdict == 'bounce' else '.' if verdict == 'no_bounce' else '?'
            outside = (c or {}).get("outside_validity", {}).get("jobs", 0)
            row += f"{mark:>4}{'!' if outside else ' '}"
        lines.append(row)
        if k + 1 < len(heights):
            lo = heights[k + 1]
            sep = " " * 16
            for r in radii:
                p = edge.get(r)
                t = p.get("thickness_rm") if p else None
                sep += "   ~~" if t is not None and lo < t < h else "     "
            if sep.strip():
                lines.append(sep)
    above = [f"{r:g}" for r, p in edge.items() if p.get("kind") == "above"]
    below = [f"{r:g}" for r, p in edge.items() if p.get("kind") == "below"]
    if above:
        lines.append(f"  bounces on every thickness for R_b/R_m = {', '.join(above)}")
    if below:
        lines.append(f"  bounces on no thickness for R_b/R_m = {', '.join(below)}")
    limits = {}
    for c in d["cases"]:
        for name, n in c.get("outside_validity", {}).get("by_limit", {}).items():
            limits[name] = limits.get(name, 0) + n
    if any(limits.values()):
        why = ", ".join(f"{n} {name}" for name, n in sorted(limits.items()) if n)
        n = len(d.get("outside_validity_cases", []))
        lines.append(f"  outside the model's validity (!): {why} in {n} case{'' if n == 1 else 's'}")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--campaign", required=True)
    ap.add_argument("--out", default="var")
    ap.add_argument("--token", default=os.environ.get("TALUS_TOKEN"))
    ap.add_argument("--poll", type=float, default=2.0)
    a = ap.parse_args()

    spec = json.load(open(a.campaign))
    status, body = call(a.url + "/v1/campaigns", "POST", spec, a.token)
    if status not in (200, 201):
        print(f"submit failed ({status}): {body.decode(errors='replace')}", file=sys.stderr)
        return 1
    sub = json.loads(body)
    cid = sub["id"]
    print(f"campaign {cid} ({spec.get('name', '')}): {'reused, already known' if status == 200 else 'submitted'}")

    start = time.time()
    while True:
        status, body = call(f"{a.url}/v1/campaigns/{cid}")
        if status != 200:
            print(f"\npoll failed ({status}): {body.decode(errors='replace')}", file=sys.stderr)
            return 1
        c = json.loads(body)
        p = c["progress"]
        finished = p["done"] + p["failed"] + p["cancelled"]
        rate = (c.get("rate") or {}).get("particle_steps_per_s")
        line = (f"\r{bar(p['fraction'])} {finished}/{p['total']} jobs, {p['running']} running, "
                f"{p['failed']} failed, {rate or 0:.3g} particle-steps/s, ETA {clock(c.get('eta_seconds'))}, "
                f"elapsed {clock(time.time() - start)}  ")
        sys.stdout.write(line)
        sys.stdout.flush()
        if p["queued"] + p["running"] == 0:
            break
        time.sleep(a.poll)
    print()

    os.makedirs(a.out, exist_ok=True)
    status, body = call(f"{a.url}/v1/campaigns/{cid}/diagram?format=json")
    if status != 200:
        print(f"diagram failed ({status}): {body.decode(errors='replace')}", file=sys.stderr)
        return 1
    d = json.loads(body)
    print()
    print(text_diagram(d))
    paths = {}
    for fmt in ("svg", "csv"):
        status, body = call(f"{a.url}/v1/campaigns/{cid}/diagram?format={fmt}")
        if status == 200:
            paths[fmt] = os.path.join(a.out, f"diagram-{cid}.{fmt}")
            open(paths[fmt], "wb").write(body)
    print()
    for fmt, path in paths.items():
        print(f"{fmt.upper()}: {path}")
    print(f"dashboard: {a.url}/  (campaign {cid})")
    if p["failed"]:
        print(f"note: {p['failed']} jobs failed; see {a.url}/v1/campaigns/{cid}/jobs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
