#!/usr/bin/env python3
"""A campaign's diagram as a Markdown table, rows the layer thickness, columns the boulder radius.

    python3 deploy/bench/diagram_table.py [--url http://127.0.0.1:8080] CAMPAIGN
                                          [--alpha-cri A] [--p-cri P] [--force]

Each cell is the case's bouncing locations over its locations done (`GET
/v1/campaigns/{id}/cases`, at the campaign's criteria unless --alpha-cri / --p-cri), in bold when
its verdict is significant (the confidence interval of the bounce fraction wholly on one side of
P_cri), with a ? when it is not and no location is left to run (a verdict the locations could not
decide); with --force, the
cell's mean max F_boul in MN beside it. Below the table: the cells by verdict, how many are
significant, the locations done in all. No assertion: it prints figures. Only the Python
standard library.
"""
import argparse
import json
import sys
import urllib.parse
import urllib.request


def get(url):
    with urllib.request.urlopen(url, timeout=120) as r:
        return json.load(r)


def number(x):
    return f"{x:g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("campaign")
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--alpha-cri", type=float)
    ap.add_argument("--p-cri", type=float)
    ap.add_argument("--force", action="store_true", help="the cell's mean max F_boul [MN] beside it")
    a = ap.parse_args()
    query = {k: v for k, v in (("alpha_cri", a.alpha_cri), ("p_cri", a.p_cri)) if v is not None}
    suffix = "?" + urllib.parse.urlencode(query) if query else ""
    try:
        view = get(f"{a.url}/v1/campaigns/{a.campaign}/cases{suffix}")
    except OSError as e:
        sys.exit(f"{a.url}: {e}")
    cases = {(c["radius_rm"], c["thickness_rm"]): c for c in view["cases"]}
    radii = sorted({r for r, _ in cases})
    thicknesses = sorted({h for _, h in cases})
    print(f"campaign {a.campaign}, criteria {json.dumps(view.get('criteria'))}")
    print()
    print("| H / R_m \\ R_b / R_m | " + " | ".join(number(r) for r in radii) + " |")
    print("|---" * (len(radii) + 1) + "|")
    verdicts, significant, done = {}, 0, 0
    for h in thicknesses:
        cells = []
        for r in radii:
            c = cases.get((r, h))
            if c is None:
                cells.append("")
                continue
            text = f"{c['bounced']}/{c['done']}"
            sure = c["confidence"]["significant"]
            if sure:
                text = f"**{text}**"
            elif c["pending"] == 0:
                text += " ?"
            if a.force and c["metrics"]["max_f_boul"]["n"] > 0:
                text += f", {c['metrics']['max_f_boul']['mean'] / 1e6:.2f}"
            cells.append(text)
            verdicts[c["verdict"]] = verdicts.get(c["verdict"], 0) + 1
            significant += bool(sure)
            done += c["done"]
        print(f"| {number(h)} | " + " | ".join(cells) + " |")
    print()
    print(f"{len(cases)} cells: " + ", ".join(f"{v} {n}" for v, n in sorted(verdicts.items()))
          + f"; significant {significant}; locations done {done}")


if __name__ == "__main__":
    main()
