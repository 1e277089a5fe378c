#!/usr/bin/env python3
"""Campaigns run one after another on one fresh talusd: what each cost, what fidelity it ran at,
how two of them compare, and what the store then predicts for another spec.

    python3 deploy/bench/campaign_sequence.py [--build build] [--workers N] [--cache-dir DIR]
        [--keep] [--compare REF:CAND ...] [--patch N:JSON ...] [--dry-run FILE ...]
        [--dry-run-patch JSON ...] CAMPAIGN.json ...

Each campaign is submitted once the previous one is over (queued, running and piloting no more)
and printed with its wall from submission to its last job's end, its jobs done and failed, the
sum of its jobs' walls, the wall the dry run predicted just before it was submitted (the cost
model on the store as the campaigns before it left it), each case's engine rate and simulated
fraction of the duration, and its fidelity (GET /v1/campaigns/{id}/fidelity): in mode auto the choice,
its basis and reason, each pilot case's locations and, per candidate, whether it was accepted,
its cost ratio to the reference and its reasons. --compare 1:2 then runs fidelity_compare.py on
the 1st (reference) and 2nd campaign of the sequence; --patch N:JSON merges a JSON object into
the N-th campaign's spec before it is submitted (objects merged key by key, other values
replaced: the same file at other knobs); --dry-run FILE asks POST /v1/campaigns?dry_run=true
for FILE on the store as the sequence left it (the cost model calibrated on every run above),
as it is and once more with each --dry-run-patch JSON merged in. talusd runs on a temporary data directory and, unless
--cache-dir, a temporary sample cache (samples deposited afresh). No assertion: it prints figures.

Only the Python standard library.
"""
import argparse
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import time

from eta_accuracy import ROOT, call, start_talusd, stop_talusd


def merged(spec, patch):
    out = dict(spec)
    for k, v in patch.items():
        out[k] = merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def wait_over(url, cid, interval):
    while True:
        _, c = call(f"{url}/v1/campaigns/{cid}")
        if c["state"] not in ("queued", "running", "piloting"):
            return c
        time.sleep(interval)


def print_case_rates(db, cid):
    """Per case of campaign cid, from the store: the engine's particle-steps per second of run.wall and
    the mean fraction of run.duration its done runs simulated (what the cost model calibrates on)."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = con.execute(
        "SELECT c.radius_rm, c.thickness_rm, count(*), sum(j.particle_steps) / sum(j.wall), "
        "avg(json_extract(r.run, '$.simulated') / json_extract(j.scene, '$.run.duration')) "
        "FROM jobs j JOIN results r ON r.job = j.id JOIN cases c ON c.campaign = j.campaign AND c.idx = j.case_idx "
        "WHERE j.campaign = ? AND j.state = 'done' AND j.wall > 0 GROUP BY j.case_idx ORDER BY j.case_idx", (cid,)).fetchall()
    con.close()
    for radius, thickness, n, rate, fraction in rows:
        print(f"  case R_b {radius:g} H {thickness:g}: {n} done, engine {rate:.3g} particle-steps/s, "
              f"simulated {fraction:.3f} of the duration")


def print_fidelity(f):
    s = f.get("settings") or {}
    print(f"  fidelity {f['mode']} ({f['state']}): time_step_factor {s.get('time_step_factor')}, domain {s.get('domain')}")
    if f["mode"] != "auto" or f["state"] != "chosen":
        return
    print(f"  basis {f['basis']}, candidate {f['candidate']}: {f['reason']}")
    for p in f["pilot_cases"]:
        print(f"  pilot R_b {p['radius_rm']:g} H {p['thickness_rm']:g}: {p['locations']} locations compared, "
              f"{p['outside_validity']} outside validity{'' if p['used'] else ' (no evidence)'}")
    for c in f["candidates"]:
        errors = ", ".join("-" if x["max_f_boul_error"] is None else f"{100 * x['max_f_boul_error']:.1f}%"
                           for x in c["cases"])
        ratio = "-" if c["cost_ratio"] is None else f"{c['cost_ratio']:.3f}"
        print(f"    {c['id']:<36} {'accepted' if c['accepted'] else 'refused ':<8} cost {ratio}  max F_boul error [{errors}]")
        for r in c["reasons"]:
            print(f"      {r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("campaigns", nargs="+", help="campaign spec files, run in this order")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory with talusd and talus-engine")
    ap.add_argument("--workers", type=int, default=0, help="talusd --workers (default: talusd's, one per core)")
    ap.add_argument("--cache-dir", help="sample cache (default: a fresh temporary one)")
    ap.add_argument("--compare", action="append", default=[], help="REF:CAND, 1-based positions in the sequence")
    ap.add_argument("--patch", action="append", default=[], help="N:JSON merged into the N-th campaign (1-based)")
    ap.add_argument("--dry-run", action="append", default=[], help="a spec to price on the store at the end")
    ap.add_argument("--dry-run-patch", action="append", default=[], help="JSON merged into each --dry-run spec, priced too")
    ap.add_argument("--interval", type=float, default=2.0, help="seconds between polls")
    ap.add_argument("--keep", action="store_true", help="keep the temporary data directory")
    a = ap.parse_args()

    data = tempfile.mkdtemp(prefix="talus-sequence-")
    cache = a.cache_dir or os.path.join(data, "cache")
    proc, url = start_talusd(a.build, data, cache, a.workers)
    ids = []
    try:
        patches = {}
        for p in a.patch:
            n, text = p.split(":", 1)
            patches[int(n)] = merged(patches.get(int(n), {}), json.loads(text))
        for k, path in enumerate(a.campaigns, 1):
            spec = merged(json.load(open(path)), patches.get(k, {}))
            if k in patches:
                path += " + " + json.dumps(patches[k])
            _, dry = call(url + "/v1/campaigns?dry_run=true", spec)
            predicted = dry.get("total", {}).get("wall_seconds") if isinstance(dry, dict) else None
            t0 = time.time()
            status, c = call(url + "/v1/campaigns", spec)
            if status not in (200, 201):
                sys.exit(f"{path}: refused ({status}): {c}")
            cid = c["id"]
            ids.append(cid)
            c = wait_over(url, cid, a.interval)
            _, jobs = call(f"{url}/v1/campaigns/{cid}/jobs")
            ends = [j["finished_at"] for j in jobs["jobs"] if j["finished_at"] is not None]
            p = c["progress"]
            job_wall = sum(j.get("wall") or 0 for j in jobs["jobs"])
            print(f"{path}: {cid} {c['state']}, {(max(ends) if ends else time.time()) - t0:.1f} s from submission "
                  f"to the last job's end; {p['done']} done, {p['failed']} failed, {p['cancelled']} cancelled; "
                  f"{job_wall:.1f} s of job wall; the dry run before it predicted "
                  + ("--" if predicted is None else f"{predicted:.1f} s") + f" (model {dry.get('model', {}).get('source')})")
            _, f = call(f"{url}/v1/campaigns/{cid}/fidelity")
            print_fidelity(f)
            print_case_rates(os.path.join(data, "talus.db"), cid)
        for pair in a.compare:
            ref, cand = (ids[int(k) - 1] for k in pair.split(":"))
            print(f"\ncompare {ref} (reference) with {cand}:")
            sys.stdout.flush()
            subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "fidelity_compare.py"),
                            "--url", url, ref, cand], check=False)
        priced = [(path, json.load(open(path))) for path in a.dry_run]
        priced += [(f"{path} + {text}", merged(spec, json.loads(text))) for path, spec in list(priced) for text in a.dry_run_patch]
        for path, spec in priced:
            status, d = call(url + "/v1/campaigns?dry_run=true", spec)
            if status != 200:
                print(f"{path}: dry run refused ({status}): {d}")
                continue
            t = d["total"]
            print(f"\ndry run {path} (model {d['model']['source']}, {d['model']['done_jobs']} done jobs): {d['jobs']} jobs, "
                  f"{t['particle_steps']:.3g} particle-steps, {t['core_hours']:.3g} core-hours, "
                  f"{t['wall_seconds'] / 3600:.3g} h wall on {d['workers']} workers")
            if d.get("adaptive"):
                low = d["adaptive"]["lowest"]
                print(f"  adaptive, every case at its fewest locations ({d['adaptive']['fewest_locations_no_bounce']} or "
                      f"{d['adaptive']['fewest_locations_bounce']}): {low['particle_steps']:.3g} particle-steps, "
                      f"{low['wall_seconds'] / 3600:.3g} h")
    finally:
        stop_talusd(proc, data, a.keep)


if __name__ == "__main__":
    main()
