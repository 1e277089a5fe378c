#!/usr/bin/env python3
"""HTTP load: requests per second and latency percentiles of talusd's main GET routes, many clients
at once, while a campaign runs (its workers busy on both cores, as in real use).

    bash deploy/setup.sh wrk                       # the load tool, Debian's wrk
    python3 deploy/bench/http_load.py [--build build] [--connections 64] [--seconds 10]
                                      [--threads 2] [--workers 2]

talusd runs on a temporary data directory with the bundled 2D diagram campaign (693 jobs) running
through the measurement, after the tiny 2D campaign has completed (so the diagram, cases, stats
and series routes have data). For each route, wrk runs `--seconds` with `--connections` open
connections (kept alive) on `--threads` threads, against the loopback; the table gives requests
per second, latency p50 / p99 / max as wrk measured them, and non-2xx answers. wrk and talusd
share the machine's cores with the campaign's workers: figures are of that whole machine. No
assertion: it prints figures.
"""
import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from eta_accuracy import ROOT, call, start_talusd  # noqa: E402

CAMPAIGNS = os.path.join(ROOT, "schemas", "examples", "campaigns")


def wait_completed(url, cid, deadline_s=600):
    deadline = time.time() + deadline_s
    while time.time() < deadline:
        status, c = call(f"{url}/v1/campaigns/{cid}")
        if status == 200 and c["state"] == "completed":
            return c
        time.sleep(0.2)
    sys.exit(f"campaign {cid} did not complete")


def to_ms(text):
    m = re.match(r"([\d.]+)(us|ms|s)", text)
    if not m:
        return float("nan")
    v = float(m.group(1))
    return v / 1000 if m.group(2) == "us" else v * 1000 if m.group(2) == "s" else v


def wrk(url, threads, connections, seconds):
    out = subprocess.run(["wrk", "-t", str(threads), "-c", str(connections), "-d", f"{seconds}s", "--latency", url],
                         capture_output=True, text=True).stdout
    rps = re.search(r"Requests/sec:\s+([\d.]+)", out)
    lat = dict(re.findall(r"^\s+(50|99)%\s+(\S+)", out, re.M))
    mx = re.search(r"Latency\s+\S+\s+\S+\s+(\S+)", out)
    non2xx = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", out)
    errors = re.search(r"Socket errors: (.*)", out)
    return {"rps": float(rps.group(1)) if rps else float("nan"), "p50": to_ms(lat.get("50", "")),
            "p99": to_ms(lat.get("99", "")), "max": to_ms(mx.group(1)) if mx else float("nan"),
            "non2xx": int(non2xx.group(1)) if non2xx else 0, "errors": errors.group(1) if errors else ""}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--connections", type=int, default=64)
    ap.add_argument("--seconds", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2, help="wrk threads")
    ap.add_argument("--workers", type=int, default=2, help="talusd --workers (busy through the measurement)")
    a = ap.parse_args()
    if not shutil.which("wrk"):
        sys.exit("wrk is missing: bash deploy/setup.sh wrk")
    data = tempfile.mkdtemp(prefix="talus-load-")
    proc, url = start_talusd(a.build, data, os.path.join(data, "cache"), a.workers)
    try:
        _, tiny = call(f"{url}/v1/campaigns", json.load(open(os.path.join(CAMPAIGNS, "campaign-2d-tiny.json"))))
        wait_completed(url, tiny["id"])
        _, busy = call(f"{url}/v1/campaigns", json.load(open(os.path.join(CAMPAIGNS, "campaign-2d-diagram.json"))))
        cid = tiny["id"]
        routes = ["/healthz", "/v1/campaigns", f"/v1/campaigns/{cid}", f"/v1/campaigns/{cid}/diagram",
                  f"/v1/campaigns/{cid}/diagram?format=svg", f"/v1/campaigns/{cid}/cases/0/stats",
                  f"/v1/campaigns/{cid}/jobs", f"/v1/jobs/{cid}-0-0", f"/v1/jobs/{cid}-0-0/series?format=csv",
                  "/v1/workers", "/metrics"]
        print(f"machine: {platform.machine()}, {os.cpu_count()} cores; wrk -t{a.threads} -c{a.connections} "
              f"-d{a.seconds}s per route, talusd with {a.workers} busy workers (campaign {busy['id']} running)")
        print(f"{'route':48s} {'req/s':>9s} {'p50 ms':>8s} {'p99 ms':>8s} {'max ms':>8s} {'non-2xx':>8s}")
        for r in routes:
            w = wrk(url + r, a.threads, a.connections, a.seconds)
            print(f"{r:48s} {w['rps']:9.0f} {w['p50']:8.2f} {w['p99']:8.2f} {w['max']:8.1f} {w['non2xx']:8d}"
                  + (f"  socket errors: {w['errors']}" if w["errors"] else ""))
        _, c = call(f"{url}/v1/campaigns/{busy['id']}")
        print(f"campaign {busy['id']} meanwhile: {c['progress']['done']} of {c['progress']['total']} jobs done")
        # What the server refused or cut (the non-2xx above that are no route's own answer).
        metrics = urllib.request.urlopen(f"{url}/metrics").read().decode()
        counts = {name: value for name, value in re.findall(
            r"^(talus_http_(?:connections_refused_total\{[^}]*\}|request_timeouts_total)) (\d+)$", metrics, re.M)}
        print("talusd: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    finally:
        proc.terminate()
        proc.wait()
        shutil.rmtree(data, ignore_errors=True)


if __name__ == "__main__":
    main()
