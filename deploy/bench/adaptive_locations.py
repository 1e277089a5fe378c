#!/usr/bin/env python3
"""How many locations an adaptive case runs, by how many of its locations bounce.

A case of N planned locations of which m bounce runs them in an order taken here as random (the
campaign's space-filling order is fixed, not random: this is the model of a case whose bouncing
locations are not laid out along that order). After each done location the case is judged as
common/verdict_confidence.h says: the exact (Clopper-Pearson) interval of the bounce fraction at
one level per look wholly at or above P_cri (bounces) or below it (does not) stops the case. The
level is the narrowest at which any look of the N shows a wrong significant verdict with chance
at most 1 - C whatever the bounce probability, found here by bisection on an exact walk at
p = P_cri over tail sums (`look_level`; --design bonferroni: 1 - (1 - C) / N, the former bound). The walk over (done, bounced) is exact for a random order
without replacement (hypergeometric steps), so the table is the case's law, not a simulation.
The interval's ends are found here by bisection on exact binomial tail sums (Python's integers),
not by the daemon's Boost.Math code: the script is also a check of the level and of the fewest
counts the dry run prints (9 bouncing and 5 not for 49 at P_cri 0.6; 15 and 9 under Bonferroni).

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


def family_error(N, p_cri, level):
    """The largest chance, over every bounce probability p, that a case judged after each of its N
    locations at the interval level `level` ever shows a significant verdict on the wrong side of
    p_cri (paths ending at their first wrong look): the worse of its two one-sided errors at p =
    p_cri, where they peak. A look's interval clears p_cri exactly when a binomial tail at p_cri is
    at most (1 - level) / 2 (low >= p_cri: x or more of n have at most that chance; high < p_cri: x
    or fewer have less), so the looks are read off tail sums at p_cri, not off intervals."""
    tail = (1 - level) / 2
    errors = []
    for side in (1, -1):  # wrongly bounces (p just below p_cri), wrongly does not (p = p_cri)
        alive, wrong = {0: 1.0}, 0.0
        for n in range(1, N + 1):
            nxt = {}
            for x, q in alive.items():
                nxt[x + 1] = nxt.get(x + 1, 0.0) + q * p_cri
                nxt[x] = nxt.get(x, 0.0) + q * (1 - p_cri)
            for x in list(nxt):
                if side > 0:
                    hit = sum(comb(n, j) * p_cri**j * (1 - p_cri) ** (n - j) for j in range(x, n + 1)) <= tail
                else:
                    hit = sum(comb(n, j) * p_cri**j * (1 - p_cri) ** (n - j) for j in range(0, x + 1)) < tail
                if hit:
                    wrong += nxt.pop(x)
            alive = nxt
        errors.append(wrong)
    return max(errors)


@functools.lru_cache(maxsize=None)
def look_level(N, p_cri, confidence, design="exact"):
    """The level of each look. bonferroni: 1 - (1 - confidence) / N. exact: the narrowest level
    whose family error (above) is at most 1 - confidence, by bisection between one look's
    2 confidence - 1 and Bonferroni's (which never exceeds it)."""
    bonferroni = 1 - (1 - confidence) / N
    if design == "bonferroni":
        return bonferroni
    lo, hi = 2 * confidence - 1, bonferroni
    if family_error(N, p_cri, lo) <= 1 - confidence:
        return lo
    for _ in range(50):
        mid = (lo + hi) / 2
        if family_error(N, p_cri, mid) <= 1 - confidence:
            hi = mid
        else:
            lo = mid
    return hi


def law(N, m, p_cri, confidence, curtail, design="exact"):
    level = look_level(N, p_cri, confidence, design)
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
    ap.add_argument("--design", choices=["exact", "bonferroni"], default="exact",
                    help="the level of each look: exact (the daemon's) or Bonferroni's bound")
    a = ap.parse_args()
    N = a.locations
    rows = [law(N, m, a.p_cri, a.confidence, not a.no_curtail, a.design) for m in range(N + 1)]
    plain = rows if a.no_curtail else [law(N, m, a.p_cri, a.confidence, False, a.design) for m in range(N + 1)]
    level = look_level(N, a.p_cri, a.confidence, a.design)
    print(f"{N} locations, P_cri {a.p_cri}, confidence {a.confidence} over {N} looks ({a.design}: each look at"
          f" {level:.10f}, a wrong significant verdict at most {family_error(N, a.p_cri, level):.4f})"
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
