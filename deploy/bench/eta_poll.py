#!/usr/bin/env python3
"""A campaign's progress and ETA as a dashboard sees them, one line per poll, until it is over.

    python3 deploy/bench/eta_poll.py [--url http://127.0.0.1:8080] CAMPAIGN [--every 120]
                                     [--out FILE]

Each line: the UTC time, the hours since the campaign's submission, its state, its jobs done,
running, queued and cancelled, `eta_seconds` (or `eta_reason` when null) and their sum with the
time since submission, the whole wall the ETA forecasts at that moment (across stops of talusd,
the time since submission includes them: subtract the idle stretches campaign_wall.py prints).
A poll that finds talusd down prints so and goes on. Appends to --out when given (a run of hours
is polled by a process that may outlive its terminal: run it under nohup). No assertion: it
prints figures. Only the Python standard library.
"""
import argparse
import json
import sys
import time
import urllib.request


def line(url, cid):
    with urllib.request.urlopen(f"{url}/v1/campaigns/{cid}", timeout=60) as r:
        c = json.load(r)
    p = c["progress"]
    since = time.time() - c["created"]
    eta = c.get("eta_seconds")
    head = (f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} {since / 3600:6.2f} h {c['state']:>9} "
            f"done {p.get('done')} running {p.get('running')} queued {p.get('queued')} "
            f"cancelled {p.get('cancelled')}")
    if eta is None:
        return head + f" eta null ({c.get('eta_reason')})", c["state"]
    return head + f" eta {eta / 3600:.2f} h, whole {(since + eta) / 3600:.2f} h", c["state"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("campaign")
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--every", type=float, default=120, help="[s] between polls")
    ap.add_argument("--out", help="append the lines to this file")
    a = ap.parse_args()
    out = open(a.out, "a", encoding="utf-8") if a.out else sys.stdout
    while True:
        try:
            text, state = line(a.url, a.campaign)
        except OSError as e:
            text, state = f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} talusd not answering: {e}", None
        print(text, file=out, flush=True)
        if state not in (None, "queued", "running", "piloting"):
            return 0
        time.sleep(a.every)


if __name__ == "__main__":
    sys.exit(main())
