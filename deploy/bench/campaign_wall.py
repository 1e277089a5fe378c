#!/usr/bin/env python3
"""What a campaign's run has cost so far, from its store, however often talusd was stopped.

    python3 deploy/bench/campaign_wall.py DATA_DIR [CAMPAIGN] [--gap 120]

Reads DATA_DIR/talus.db read-only (safe beside a running talusd). CAMPAIGN defaults to the
newest. Prints its jobs by state, the cases a stop of adaptive locations ended (their queued
locations cancelled; or the campaign cancelled) and the locations each case has done, then the wall: the time with at least
one of its jobs, or one of its pilot studies' (mode auto), running, found by merging the jobs'
attempts' claim-to-end spans (the store's `attempts`: an attempt that talusd's stop interrupted,
its job requeued, counts for the time it ran, as one that failed does), and the stretches without
one longer than --gap seconds (talusd stopped, or the pilot choosing), which that wall leaves
out. No assertion: it prints figures.

Only the Python standard library.
"""
import argparse
import collections
import os
import sqlite3
import sys
import time


def merged_spans(spans):
    """Sorted, overlapping (start, end) spans merged."""
    out = []
    for s, e in sorted(spans):
        if out and s <= out[-1][1]:
            out[-1][1] = max(out[-1][1], e)
        else:
            out.append([s, e])
    return out


def read_store(data_dir, campaign, columns="id"):
    """(a read-only connection to DATA_DIR/talus.db, the campaign's `columns`): CAMPAIGN, or the
    newest impact campaign when None; exits saying why when there is no such store or campaign."""
    path = os.path.join(data_dir, "talus.db")
    if not os.path.exists(path):
        sys.exit(f"no store at {path}")
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    query = f"SELECT {columns} FROM campaigns WHERE "
    row = (db.execute(query + "id = ?", (campaign,)) if campaign else
           db.execute(query + "kind = 'campaign' ORDER BY seq DESC LIMIT 1")).fetchone()
    if not row:
        sys.exit(f"no campaign {campaign!r}" if campaign else "no campaign in the store")
    return db, row


def stamp(t):
    return time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(t))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data_dir")
    ap.add_argument("campaign", nargs="?")
    ap.add_argument("--gap", type=float, default=120, help="[s] the idle stretches printed")
    a = ap.parse_args()
    db, (cid, name, created) = read_store(a.data_dir, a.campaign, "id, name, created")
    pilots = [r[0] for r in db.execute("SELECT study FROM pilots WHERE campaign = ?", (cid,))]
    states = dict(db.execute("SELECT state, count(*) FROM jobs WHERE campaign = ? GROUP BY state", (cid,)).fetchall())
    stopped = db.execute("SELECT count(DISTINCT case_idx) FROM jobs WHERE campaign = ? AND state = 'cancelled'",
                         (cid,)).fetchone()[0]
    done_by_case = collections.Counter(
        n for (n,) in db.execute("SELECT count(*) FROM jobs WHERE campaign = ? AND state = 'done' GROUP BY case_idx", (cid,)))
    print(f"campaign {cid} ({name}), submitted {stamp(created)} UTC; pilot studies: {', '.join(pilots) or 'none'}")
    print("jobs: " + ", ".join(f"{k} {v}" for k, v in sorted(states.items())))
    print(f"cases with locations cancelled (the adaptive stop, or the campaign cancelled): {stopped}; "
          "cases by locations done: "
          + ", ".join(f"{n}: {c}" for n, c in sorted(done_by_case.items())))
    ids = [cid] + pilots
    def attempt_spans(campaigns, outcome=None):
        query = (f"SELECT a.started, a.finished FROM attempts a JOIN jobs j ON j.id = a.job WHERE j.campaign IN "
                 f"({','.join('?' * len(campaigns))}) AND a.started IS NOT NULL")
        if outcome:
            return db.execute(query + " AND a.outcome = ?", [*campaigns, outcome]).fetchall()
        return db.execute(query, campaigns).fetchall() if campaigns else []

    spans = attempt_spans(ids)
    if not spans:
        print("no job has finished yet")
        return
    busy = merged_spans(spans)
    wall = sum(e - s for s, e in busy)
    pilot_wall = sum(e - s for s, e in merged_spans(attempt_spans(pilots)))
    lost = attempt_spans(ids, "interrupted")
    job_wall = db.execute("SELECT coalesce(sum(wall), 0) FROM jobs WHERE campaign = ? AND state = 'done'", (cid,)).fetchone()[0]
    print(f"first claim {stamp(busy[0][0])}, last result {stamp(busy[-1][1])} UTC")
    print(f"wall with a job running: {wall / 3600:.2f} h (pilot studies {pilot_wall / 3600:.2f} h); "
          f"sum of the campaign's job walls {job_wall / 3600:.2f} h")
    if lost:
        print(f"  of which attempts interrupted by a stop of talusd (their jobs requeued, run again): {len(lost)}, "
              f"{sum(e - s for s, e in lost) / 60:.1f} min of slot time")
    for (s0, e0), (s1, _) in zip(busy, busy[1:]):
        if s1 - e0 > a.gap:
            print(f"  idle {stamp(e0)} - {stamp(s1)} UTC ({(s1 - e0) / 60:.1f} min), left out")


if __name__ == "__main__":
    main()
