#!/usr/bin/env python3
"""How many locations an adaptive case runs, by how many of its locations bounce.

A case of N planned locations of which m bounce runs them in an order taken here as random (the
campaign's space-filling order is fixed, not random: this is the model of a case whose bouncing
locations are not laid out along that order). After each done location the case is judged as
common/verdict_confidence.h says: the exact (Clopper-Pearson) interval of the bounce fraction at
the level 1 - (1 - C) / N (Bonferroni over the N looks) wholly at or above P_cri (bounces) or
below it (does not) stops the case. The walk over (done, bounced) is exact for a random order
without replacement (hypergeometric steps), so the table is the case's law, not a simulation.
The interval's ends are found here by bisection on exact binomial tail sums (Python's integers),
not by the daemon's Boost.Math code: the script is also a check of the fewest counts the dry run
prints (9 and 15 for 49 at P_cri 0.6).

Prints per m: the bounce fraction m/N, the expected locations run, the chance of running all N
undecided, and the chance of stopping on the wrong verdict (the verdict of m/N against P_cri).
With --fractions F1,F2,...: the mean locations of a diagram whose cells have those fractions.
"""
import argparse
import functools
from math import comb


def tail_at_least(k, n, p):
    """P(X >= k) for X ~ Binomial(n, p)."""
    return sum(comb(n, j) * p**j * (1 - p) ** (n - j) for j in range(k, n + 1))


def solve(f, target):
    """p in [0, 1] with f(p) = target, f increasing in p (bisection to 1e-12)."""
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = (lo + hi) / 2
        if f(mid) < target:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


@functools.lru_cache(maxsize=None)
def interval(k, n, level):
    """The exact two-sided interval of k successes in n at `level` (each tail (1 - level) / 2)."""
    tail = (1 - level) / 2
    # low: P(X >= k | low) = tail; high: P(X <= k | high) = tail, i.e. P(X >= k + 1 | high) = 1 - tail.
    low = 0.0 if k == 0 else solve(lambda p: tail_at_least(k, n, p), tail)
    high = 1.0 if k == n else solve(lambda p: tail_at_least(k + 1, n, p), 1 - tail)
    return low, high


def decided(k, n, looks_level, p_cri, N=None):
    """None while open; True when it bounces, False when it does not. With N (curtailment): also
    when the verdict of all N locations is the same whatever the N - n left give."""
    if N is not None:
        if k / N >= p_cri:
            return True
        if (k + N - n) / N < p_cri:
            return False
    low, high = interval(k, n, looks_level)
    if low >= p_cri:
        return True
    if high < p_cri:
        return False
    return None


def law(N, m, p_cri, confidence, curtail):
    level = 1 - (1 - confidence) / N
    states = {0: 1.0}  # bounced so far -> probability, among the open cases at n done
    expected, wrong, undecided = 0.0, 0.0, 0.0
    truth = m / N >= p_cri
    for n in range(N):
        nxt = {}
        for k, p in states.items():
            up = (m - k) / (N - n)
            for k2, q in ((k + 1, up), (k, 1 - up)):
                if q <= 0:
                    continue
                v = decided(k2, n + 1, level, p_cri, N if curtail else None)
                if v is None and n + 1 < N:
                    nxt[k2] = nxt.get(k2, 0.0) + p * q
                else:
                    expected += (n + 1) * p * q
                    if v is None:
                        undecided += p * q
                    elif v != truth:
                        wrong += p * q
        states = nxt
    return expected, undecided, wrong


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--locations", type=int, default=49, help="planned per case (3D diagram: 49)")
    ap.add_argument("--p-cri", type=float, default=0.6)
    ap.add_argument("--confidence", type=float, default=0.95)
    ap.add_argument("--fractions", help="the cells' bounce fractions, comma-separated")
    ap.add_argument("--no-curtail", action="store_true",
                    help="the interval alone: no stop when the remaining locations cannot change the verdict")
    a = ap.parse_args()
    N = a.locations
    rows = [law(N, m, a.p_cri, a.confidence, not a.no_curtail) for m in range(N + 1)]
    plain = rows if a.no_curtail else [law(N, m, a.p_cri, a.confidence, False) for m in range(N + 1)]
    print(f"{N} locations, P_cri {a.p_cri}, confidence {a.confidence} over {N} looks (Bonferroni)"
          + ("" if a.no_curtail else ", and curtailed: a case also stops once its remaining"
             " locations cannot change its verdict over all of them"))
    print(" m  fraction  expected run  (interval alone)  all run undecided  wrong verdict")
    for m, (e, u, w) in enumerate(rows):
        print(f"{m:2d}  {m / N:8.3f}  {e:12.2f}  {plain[m][0]:16.2f}  {u:17.3f}  {w:13.4f}")
    if a.fractions:
        fs = [float(f) for f in a.fractions.split(",")]
        runs = [rows[round(f * N)][0] for f in fs]
        print(f"cells {len(fs)}: mean {sum(runs) / len(runs):.2f} locations of {N} "
              f"({sum(runs) / len(runs) / N:.3f} of every location)")


if __name__ == "__main__":
    main()
