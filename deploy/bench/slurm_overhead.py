#!/usr/bin/env python3
"""What does the Slurm backend cost per job against the local workers? Runs one campaign on a
fresh talusd with --backend local, then on a fresh talusd with --backend slurm on a private
single-node Slurm (deploy/slurm/private-cluster.sh, started and stopped here), on the same warm
sample cache, and prints per backend: the campaign's wall (submit to completed), and per job the
overhead = (finished - claimed) - the engine's own wall: for local the pipe round trip and the
store; for Slurm also the sbatch, the wait for the scheduler to start the task, the task's
process start and sample load, and the ingest (answers are looked for every second, squeue at
--poll-interval). Slurm gets --max-in-flight equal to the local workers (unless --in-flight), so
no task waits for a CPU another task holds and the overhead is the backend's own.

    python3 deploy/bench/slurm_overhead.py [--build build] [--campaign FILE] [--slots 2]
                                           [--poll-interval 1] [--in-flight N]

Default campaign: campaign-2d-tiny.json (16 short jobs). No assertion: it prints figures.
Only the Python standard library.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from eta_accuracy import ROOT, call, start_talusd, stop_talusd  # noqa: E402

DEFAULT_CAMPAIGN = os.path.join(ROOT, "schemas", "examples", "campaigns", "campaign-2d-tiny.json")


def run_campaign(url, spec):
    t0 = time.time()
    status, doc = call(url + "/v1/campaigns", spec)
    if status not in (200, 201):
        sys.exit(f"submit: {status} {doc}")
    cid = doc["id"]
    while True:
        _, c = call(f"{url}/v1/campaigns/{cid}")
        if c["state"] not in ("queued", "running", "piloting"):
            break
        time.sleep(0.2)
    wall = time.time() - t0
    _, jobs = call(f"{url}/v1/campaigns/{cid}/jobs")
    over = [j["finished_at"] - j["started_at"] - j["wall"] for j in jobs["jobs"] if j["state"] == "done"]
    return c["state"], wall, over


def measure(name, build, data, cache, slots, spec, extra):
    os.makedirs(data)
    proc, url = start_talusd(build, data, cache, slots, extra)
    try:
        state, wall, over = run_campaign(url, spec)
    finally:
        stop_talusd(proc, data, keep=False)
    print(f"{name:8s} {state:9s} {len(over):4d} jobs  campaign {wall:7.1f} s  per-job overhead: "
          f"mean {statistics.mean(over):6.2f} s, median {statistics.median(over):6.2f} s, max {max(over):6.2f} s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--campaign", default=DEFAULT_CAMPAIGN)
    ap.add_argument("--slots", type=int, default=2, help="local workers, and Slurm tasks in flight")
    ap.add_argument("--poll-interval", type=float, default=1.0)
    ap.add_argument("--in-flight", type=int, default=0,
                    help="Slurm tasks in flight (default: --slots; more lets Slurm queue them itself)")
    a = ap.parse_args()
    spec = json.load(open(a.campaign))
    tmp = tempfile.mkdtemp(prefix="talus-slurm-overhead-")
    cache = os.path.join(tmp, "cache")
    os.makedirs(cache)
    cluster = os.path.join(tmp, "cluster")
    script = os.path.join(ROOT, "deploy", "slurm", "private-cluster.sh")
    line = subprocess.run([script, "start", cluster], capture_output=True, text=True)
    if not line.stdout.startswith("SLURM_CONF="):
        sys.exit("the private Slurm did not start:\n" + line.stderr)
    os.environ["SLURM_CONF"] = line.stdout.strip().split("=", 1)[1]
    try:
        print(f"campaign {os.path.relpath(a.campaign, ROOT)}, {a.slots} slots, {a.in_flight or a.slots} Slurm tasks "
              f"in flight, poll interval {a.poll_interval} s; "
              f"{os.cpu_count()} cores")
        measure("warm-up", a.build, os.path.join(tmp, "warm"), cache, a.slots, spec, [])  # deposits the samples
        measure("local", a.build, os.path.join(tmp, "local"), cache, a.slots, spec, [])
        measure("slurm", a.build, os.path.join(tmp, "slurm"), cache, a.slots, spec,
                ["--backend", "slurm", "--spool", os.path.join(tmp, "spool"), "--poll-interval", str(a.poll_interval),
                 "--max-in-flight", str(a.in_flight or a.slots), "--max-array", str(a.in_flight or a.slots)])
    finally:
        subprocess.run([script, "stop", cluster], capture_output=True)


if __name__ == "__main__":
    main()
