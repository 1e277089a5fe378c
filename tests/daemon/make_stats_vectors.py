#!/usr/bin/env python3
"""Writes tests/daemon/stats_vectors.json: reference values for orchestrator/stats.cpp, computed
by an independent implementation (SciPy; Debian: apt-get install python3-scipy).

    /usr/bin/python3 tests/daemon/make_stats_vectors.py > tests/daemon/stats_vectors.json

Samples: seeded draws of several laws and sizes (3 <= n <= 5000). For each: n, mean, s (n - 1),
Shapiro-Wilk W and p (scipy.stats.shapiro, which implements Royston's AS R94). Pairs: the
confidence interval of the difference of means of MODEL.md 5.4 with t* = t.ppf(1 - (1 - C)/2, k),
k = min(n1 - 1, n2 - 1). The C++ test needs only the JSON, not SciPy.
"""
import json
import sys

import numpy as np
import scipy
from scipy import stats

rng = np.random.default_rng(20240501)

laws = {
    "normal": lambda n: rng.normal(1.0e6, 2.0e5, n),
    "uniform": lambda n: rng.uniform(-3.0, 5.0, n),
    "exponential": lambda n: rng.exponential(2.5, n),
    "lognormal": lambda n: rng.lognormal(0.0, 0.8, n),
    "student3": lambda n: rng.standard_t(3, n) * 4.0 + 10.0,
}
plan = [
    ("normal", 3), ("uniform", 3), ("exponential", 4), ("normal", 5), ("lognormal", 5),
    ("uniform", 6), ("normal", 7), ("exponential", 9), ("student3", 11), ("normal", 12),
    ("lognormal", 15), ("uniform", 20), ("normal", 25), ("exponential", 40), ("normal", 49),
    ("student3", 60), ("lognormal", 100), ("normal", 400), ("uniform", 1000), ("normal", 5000),
    ("exponential", 5000),
]

samples = []
for i, (law, n) in enumerate(plan):
    x = laws[law](n)
    # 10 significant digits in the file; the statistics are computed from the rounded values.
    x = np.array([float("%.10g" % v) for v in x])
    w, p = stats.shapiro(x)
    samples.append({
        "name": "%s-%d-%d" % (law, n, i),
        "x": x.tolist(),
        "n": int(n),
        "mean": float(np.mean(x)),
        "sd": float(np.std(x, ddof=1)),
        "shapiro_w": float(w),
        "shapiro_p": float(p),
    })

pairs = []
for i, (a, b, c) in enumerate([(0, 3, 0.95), (3, 6, 0.95), (6, 9, 0.95), (9, 12, 0.95),
                               (12, 14, 0.95), (14, 17, 0.95), (17, 19, 0.95), (4, 5, 0.90),
                               (13, 15, 0.99), (11, 16, 0.80)]):
    sa, sb = samples[a], samples[b]
    k = min(sa["n"] - 1, sb["n"] - 1)
    t_star = float(stats.t.ppf(1 - (1 - c) / 2, k))
    half = t_star * float(np.sqrt(sa["sd"] ** 2 / sa["n"] + sb["sd"] ** 2 / sb["n"]))
    diff = sa["mean"] - sb["mean"]
    pairs.append({
        "a": a, "b": b, "confidence": c, "dof": k, "t_star": t_star,
        "low": diff - half, "high": diff + half,
        "percent": half / sb["mean"] * 100.0,
        "zero_inside": bool(diff - half <= 0 <= diff + half),
    })

quantiles = [{"confidence": c, "dof": k, "t_star": float(stats.t.ppf(1 - (1 - c) / 2, k))}
             for c in (0.8, 0.9, 0.95, 0.99) for k in (1, 2, 3, 6, 10, 48, 399, 4999)]

json.dump({"generator": "scipy %s, numpy %s" % (scipy.__version__, np.__version__),
           "samples": samples, "pairs": pairs, "t_quantiles": quantiles},
          sys.stdout, indent=None, separators=(",", ":"))
sys.stdout.write("\n")
