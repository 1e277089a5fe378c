#!/usr/bin/env python3
"""The reference of ImpactMetrics.WaveArrivalDownAChainOfGrains (test_impact_metrics.cpp),
computed apart from the engine: N equal masses m in a line, unilateral linear springs k between
neighbours and from the last one to a wall, the first one given a unit speed toward the wall;
velocity Verlet with a step of 5e-4 / w0. Prints t_a w0, t_a the first time the wall force
exceeds 1 % of its maximum over 1.3 N / w0. k = m = 1 (w0 = 1). Plain Python, no packages.
Usage: chain_front.py [N ...]   (default 30; prints 25.66 for N = 30)"""
import sys


def arrival(n, dt=5e-4, fraction=0.01):
    u, v = [0.0] * n, [0.0] * n
    v[0] = 1.0

    def forces():
        f = [0.0] * n
        for i in range(n - 1):
            c = u[i] - u[i + 1]
            if c > 0:
                f[i] -= c
                f[i + 1] += c
        wall = max(u[-1], 0.0)
        f[-1] -= wall
        return f, wall

    f, wall = forces()
    t, history = 0.0, []
    while t < 1.3 * n:
        for i in range(n):
            v[i] += 0.5 * dt * f[i]
            u[i] += dt * v[i]
        f, wall = forces()
        for i in range(n):
            v[i] += 0.5 * dt * f[i]
        t += dt
        history.append((t, wall))
    top = max(w for _, w in history)
    return next(t for t, w in history if w > fraction * top)


if __name__ == "__main__":
    for n in [int(a) for a in sys.argv[1:]] or [30]:
        print(n, round(arrival(n), 2))
