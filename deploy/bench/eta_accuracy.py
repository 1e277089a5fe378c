#!/usr/bin/env python3
"""How right is a campaign's ETA? Runs one campaign on a fresh talusd and compares, at every poll,
the eta_seconds it showed with the time that really remained (known once the campaign is done).

    python3 deploy/bench/eta_accuracy.py [--build build] [--campaign FILE] [--interval 5]
                                         [--workers N] [--cache-dir DIR] [--keep]

Default campaign: the bundled 2D diagram that deploy/run.sh runs (693 jobs, about 3 min on 2
cores). talusd runs on a temporary data directory (and, unless --cache-dir, a temporary sample
cache, so the samples are deposited afresh as on a first run). Before submitting, the script asks
for the dry run (POST /v1/campaigns?dry_run=true) and prints its prediction. Then, per poll: the
elapsed time, the fraction done, eta_seconds, the true remaining time (the last job's finish
minus the poll's time) and the relative error (eta - true) / true; then the worst error from
10 % done onwards (and over 10-90 %, where the true remaining time is not tiny); last, the cost
model's overhead per job and deposition seconds per grain as the run left them. No assertion:
it prints figures.

Only the Python standard library.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEFAULT_CAMPAIGN = os.path.join(ROOT, "schemas", "examples", "campaigns", "campaign-2d-diagram.json")


def call(url, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method="GET" if data is None else "POST")
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, json.load(r)
    except urllib.error.HTTPError as e:
        return e.code, json.load(e)


def start_talusd(build, data, cache, workers, extra=()):
    port_file = os.path.join(data, "port")
    args = [os.path.join(build, "api", "talusd"), "--listen", "127.0.0.1:0", "--port-file", port_file,
            "--data-dir", data, "--cache-dir", cache, "--engine", os.path.join(build, "engine", "talus-engine")]
    if workers:
        args += ["--workers", str(workers)]
    args += list(extra)
    log = open(os.path.join(data, "talusd.log"), "w")
    proc = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT)
    deadline = time.time() + 60
    while not (os.path.exists(port_file) and open(port_file).read().strip()):
        if proc.poll() is not None or time.time() > deadline:
            sys.exit("talusd did not start; see " + log.name)
        time.sleep(0.1)
    return proc, "http://127.0.0.1:" + open(port_file).read().strip()


def stop_talusd(proc, data, keep):
    proc.terminate()
    proc.wait()
    if keep:
        print("data kept in", data)
    else:
        shutil.rmtree(data, ignore_errors=True)


def clock(seconds):
    return "--" if seconds is None else f"{seconds:7.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory with talusd and talus-engine")
    ap.add_argument("--campaign", default=DEFAULT_CAMPAIGN)
    ap.add_argument("--interval", type=float, default=5.0, help="seconds between polls")
    ap.add_argument("--workers", type=int, default=0, help="talusd --workers (default: talusd's, one per core)")
    ap.add_argument("--cache-dir", help="sample cache (default: a fresh temporary one)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary data directory")
    a = ap.parse_args()

    data = tempfile.mkdtemp(prefix="talus-eta-")
    cache = a.cache_dir or os.path.join(data, "cache")
    proc, url = start_talusd(a.build, data, cache, a.workers)
    try:
        spec = json.load(open(a.campaign))
        status, dry = call(url + "/v1/campaigns?dry_run=true", spec)
        if status != 200:
            sys.exit(f"dry run refused ({status}): {dry}")
        total = dry["total"]
        print(f"campaign {a.campaign}: {dry['jobs']} jobs on {dry['workers']} workers")
        print(f"dry run (model {dry['model']['source']}, {dry['model']['done_jobs']} done jobs): "
              f"{total['particle_steps']:.3g} particle-steps, {total['core_hours']:.3g} core-hours, "
              f"{total['wall_seconds']:.0f} s wall")

        status, c = call(url + "/v1/campaigns", spec)
        if status not in (200, 201):
            sys.exit(f"submit refused ({status}): {c}")
        cid, t0 = c["id"], time.time()
        polls = []  # (unix time, fraction done, eta_seconds)
        latencies = []  # [s] of each GET of the campaign (the cost model runs in it)
        while True:
            asked = time.time()
            _, c = call(url + "/v1/campaigns/" + cid)
            latencies.append(time.time() - asked)
            polls.append((time.time(), c["progress"]["fraction"], c.get("eta_seconds")))
            if c["state"] not in ("queued", "running", "piloting"):
                break
            time.sleep(a.interval)
        _, jobs = call(url + "/v1/campaigns/" + cid + "/jobs")
        end = max(j["finished_at"] for j in jobs["jobs"] if j["finished_at"] is not None)
        p = c["progress"]
        print(f"actual: {end - t0:.1f} s wall, {p['done']} done, {p['failed']} failed; "
              f"{c['rate']['measured_particle_steps_per_s']:.3g} particle-steps/s measured per slot")
        print(f"GET /v1/campaigns/{cid}: mean {1000 * sum(latencies) / len(latencies):.1f} ms, "
              f"max {1000 * max(latencies):.1f} ms over {len(latencies)} polls")
        print(f"\n{'elapsed':>8} {'done':>6} {'eta_s':>7} {'true_s':>7} {'error':>8}")
        errors = []  # (fraction, relative error)
        for t, fraction, eta in polls:
            remaining = end - t
            if remaining <= 0:
                continue
            error = None if eta is None else (eta - remaining) / remaining
            if error is not None:
                errors.append((fraction, error))
            shown = "--" if error is None else f"{100 * error:+.1f}%"
            print(f"{t - t0:8.1f} {100 * fraction:5.1f}% {clock(eta)} {remaining:7.1f} {shown:>8}")

        def worst(lo, hi):
            window = [e for f, e in errors if lo <= f < hi]
            return max(window, key=abs) if window else None

        for lo, hi, label in ((0.1, 1.01, "from 10 % done on"), (0.1, 0.9, "over 10-90 % done")):
            w = worst(lo, hi)
            print(f"worst relative error {label}: " + ("--" if w is None else f"{100 * w:+.1f} %"))

        # The model as the campaign left it: its overhead per job, and what it now charges to
        # deposit a bed (the same spec on another seed: beds the store has not run on).
        other = json.loads(json.dumps(spec))
        other.setdefault("medium", {})["seed"] = other.get("medium", {}).get("seed", 1) + 1
        status, after = call(url + "/v1/campaigns?dry_run=true", other)
        if status == 200:
            case = after["per_case"][0]
            deps = after["total"]["depositions"]
            grains = {c["sample"]: c["grains"] for c in after["per_case"] if c["basis"]["grains"] != "store"}
            per_grain = [d["slot_seconds"] / grains[d["sample"]] for d in deps["samples"] if grains.get(d["sample"])]
            print(f"model after the run: overhead {1000 * case['job_overhead_seconds']:.0f} ms per job "
                  f"({case['basis']['overhead']}); deposition " +
                  (f"{sum(per_grain) / len(per_grain):.2e} s per grain of a bed (dimension's mean)" if per_grain else "--"))
    finally:
        stop_talusd(proc, data, a.keep)


if __name__ == "__main__":
    main()
