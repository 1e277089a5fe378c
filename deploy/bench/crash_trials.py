#!/usr/bin/env python3
"""Crash trials: a campaign interrupted at an instant drawn uniformly over its whole run, then
resumed, and checked for what the guarantees promise (nothing submitted or computed lost, nothing
stored twice, nothing stuck).

    python3 deploy/bench/crash_trials.py [--trials 100] [--what talusd|worker|disk] [--seed 1]
                                         [--campaign FILE] [--duration S] [--build build] [--workers 2]

First one uninterrupted run of the campaign gives its wall time T (submit to completed). Then each
trial, on a fresh data directory over one warm sample cache:
  talusd  SIGKILL of talusd at U(0, T) after the submit, then a new talusd on the same directory;
  worker  SIGKILL of a busy worker (from GET /v1/workers) at U(0, T), talusd going on;
  disk    talusd started with --max-store-mb at a size drawn uniformly between the store's size
          right after the submit and its size when the uninterrupted run ended, so the store
          fills (as a full disk) at a uniform point of the campaign; once /healthz says it cannot
          write or the campaign is over, talusd is stopped (SIGTERM) and started again uncapped.
Checks after each trial, in the store file and through the API: the campaign completed; every job
done with exactly one result (results rows = done jobs = all jobs), none queued or running; the
campaign's counts add up to its jobs; each attempt history ends with the job's state; PRAGMA
integrity_check is ok; for `talusd` and `disk` no attempt was charged to a job by the crash
(attempts = 1 for every job: an interrupted attempt does not count). Prints one line a trial, then
the instants' spread and the failures; exits 1 if any trial failed a check.

Only the Python standard library (sqlite3 reads the store file directly).
"""
import argparse
import json
import os
import random
import shutil
import signal
import sqlite3
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from eta_accuracy import ROOT, call, start_talusd  # noqa: E402

DEFAULT_CAMPAIGN = os.path.join(ROOT, "schemas", "examples", "campaigns", "campaign-2d-tiny.json")


def wait_completed(url, cid, deadline_s=600):
    deadline = time.time() + deadline_s
    while time.time() < deadline:
        try:
            status, c = call(f"{url}/v1/campaigns/{cid}")
            if status == 200 and c["state"] in ("completed", "cancelled"):
                return c
        except OSError:
            pass
        time.sleep(0.1)
    return None


def restart(build, data, cache, workers):
    """A new talusd on `data` (the port file of the one before removed first: it names its port)."""
    try:
        os.remove(os.path.join(data, "port"))
    except FileNotFoundError:
        pass
    return start_talusd(build, data, cache, workers)


def kill(proc):
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def store_size(data):
    """The store's logical size [bytes] (pages x page size, the WAL's pages included): what
    --max-store-mb caps."""
    db = sqlite3.connect(f"file:{os.path.join(data, 'talus.db')}?mode=ro", uri=True)
    n = db.execute("PRAGMA page_count").fetchone()[0] * db.execute("PRAGMA page_size").fetchone()[0]
    db.close()
    return n


def check(data, url, cid, total, strict_attempts):
    """The failures found (empty: the trial passed)."""
    bad = []
    c = wait_completed(url, cid)
    if c is None:
        return ["the campaign never completed after the restart"]
    p = c["progress"]
    if c["state"] != "completed":
        bad.append(f"state {c['state']}")
    if p["done"] != total or p["queued"] or p["running"] or p["failed"] or p["cancelled"]:
        bad.append(f"progress {p}")
    if p["done"] + p["failed"] + p["cancelled"] + p["queued"] + p["running"] != p["total"]:
        bad.append("counts do not add up")
    db = sqlite3.connect(f"file:{os.path.join(data, 'talus.db')}?mode=ro", uri=True)
    q = lambda sql, *a: db.execute(sql, a).fetchall()
    if q("PRAGMA integrity_check") != [("ok",)]:
        bad.append("integrity_check: " + str(q("PRAGMA integrity_check")[:3]))
    jobs = q("SELECT count(*) FROM jobs WHERE campaign = ?", cid)[0][0]
    done = q("SELECT count(*) FROM jobs WHERE campaign = ? AND state = 'done'", cid)[0][0]
    results = q("SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job WHERE j.campaign = ?", cid)[0][0]
    if not (jobs == done == results == total):
        bad.append(f"jobs {jobs}, done {done}, results {results}, expected {total}")
    stuck = q("SELECT count(*) FROM jobs WHERE state IN ('queued', 'running')")[0][0]
    if stuck:
        bad.append(f"{stuck} jobs stuck")
    # Each done job's last attempt in its history is the one that is done.
    last_not_done = q("""SELECT count(*) FROM jobs j WHERE j.state = 'done' AND
                         (SELECT a.outcome FROM attempts a WHERE a.job = j.id ORDER BY a.rowid DESC LIMIT 1)
                         IS NOT 'done'""")[0][0]
    if last_not_done:
        bad.append(f"{last_not_done} done jobs whose history does not end done")
    if strict_attempts:
        charged = q("SELECT count(*) FROM jobs WHERE campaign = ? AND attempts != 1", cid)[0][0]
        if charged:
            bad.append(f"{charged} jobs charged an attempt by the crash")
    db.close()
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--what", choices=["talusd", "worker", "disk"], default="talusd")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--campaign", default=DEFAULT_CAMPAIGN)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--duration", type=float, default=0.0,
                    help="run every job this many simulated seconds without early stop (longer jobs: kills land "
                         "inside runs, not between them); 0: the campaign as it is")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    spec = json.load(open(a.campaign))
    if a.duration > 0:
        spec.setdefault("run", {})["duration"] = a.duration
        spec.setdefault("fidelity", {})["early_stop"] = False
    root = tempfile.mkdtemp(prefix="talus-crash-")
    cache = os.path.join(root, "cache")
    os.makedirs(cache)

    # A first run warms the sample cache (its depositions are in no trial); then the uninterrupted
    # run on a fresh store, as a trial's: T, the campaign's size, the store's growth.
    for name in ("warm", "baseline"):
        data = os.path.join(root, name)
        os.makedirs(data)
        proc, url = start_talusd(a.build, data, cache, a.workers)
        t0 = time.time()
        status, sub = call(f"{url}/v1/campaigns", spec)
        size_after_submit = store_size(data)
        done = wait_completed(url, sub["id"])
        T = time.time() - t0
        size_at_end = store_size(data)
        proc.terminate()
        proc.wait()
        if done is None or done["state"] != "completed":
            sys.exit("the campaign did not complete uninterrupted")
    total = done["progress"]["total"]
    print(f"campaign {os.path.basename(a.campaign)}: {total} jobs, uninterrupted {T:.2f} s on {a.workers} workers; "
          f"store {size_after_submit} -> {size_at_end} bytes over the run")

    failures, instants = 0, []
    for i in range(a.trials):
        data = os.path.join(root, f"trial-{i}")
        os.makedirs(data)
        at = rng.uniform(0, T)
        note = ""
        extra = []
        if a.what == "disk":
            cap = rng.uniform(size_after_submit, size_at_end)
            extra = ["--max-store-mb", f"{cap / 2**20:.6f}"]
            note = f"store capped at {cap / 1024:.0f} KiB"
        proc, url = start_talusd(a.build, data, cache, a.workers, extra)
        status, sub = call(f"{url}/v1/campaigns", spec)
        if status not in (200, 201):
            print(f"trial {i}: submit answered {status}: {sub}")
            failures += 1
            kill(proc)
            continue
        cid = sub["id"]
        start = time.time()
        if a.what == "talusd":
            while time.time() - start < at:
                time.sleep(0.005)
            kill(proc)
            instants.append(at / T)
            proc, url = restart(a.build, data, cache, a.workers)
        elif a.what == "worker":
            while time.time() - start < at:
                time.sleep(0.005)
            s, w = call(f"{url}/v1/workers")
            busy = [x["pid"] for x in w.get("workers", []) if x.get("busy") and x.get("pid")]
            if busy:
                os.kill(busy[0], signal.SIGKILL)
                note = "killed a busy worker"
            else:
                note = "no busy worker at that instant"
            instants.append(at / T)
        else:  # disk: wait for the store to fill (or the campaign to end), then restart uncapped
            deadline = time.time() + 10 * T + 30
            filled_at = None
            while time.time() < deadline:
                try:
                    s, h = call(f"{url}/healthz")
                except OSError:
                    s = 0
                if s == 503:
                    filled_at = time.time() - start
                    break
                s, c = call(f"{url}/v1/campaigns/{cid}")
                if c.get("state") == "completed":
                    break
                time.sleep(0.02)
            instants.append((filled_at if filled_at is not None else T) / T)
            note += f", filled at {filled_at:.2f} s" if filled_at is not None else ", never filled"
            proc.terminate()
            proc.wait()
            proc, url = restart(a.build, data, cache, a.workers)
        bad = check(data, url, cid, total, strict_attempts=a.what != "worker")
        proc.terminate()
        proc.wait()
        when = "" if a.what == "disk" else f" at {at:6.3f} s ({at / T:4.2f} T)"
        print(f"trial {i:3d}: {a.what}{when} {note}: " + ("ok" if not bad else "; ".join(bad)))
        if bad:
            failures += 1
        else:
            shutil.rmtree(data, ignore_errors=True)
    if instants:
        q = sorted(instants)
        quart = [sum(1 for x in q if k / 4 <= x < (k + 1) / 4) for k in range(4)]
        print(f"instants over the run (fraction of T): min {q[0]:.2f}, median {q[len(q) // 2]:.2f}, "
              f"max {q[-1]:.2f}; per quarter {quart}")
    print(f"{a.trials} trials of {a.what}: {a.trials - failures} passed, {failures} failed"
          + ("" if not failures else f" (data kept in {root})"))
    if not failures:
        shutil.rmtree(root, ignore_errors=True)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
