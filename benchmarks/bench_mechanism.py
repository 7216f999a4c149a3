"""Benchmark: position and velocity analysis of 10^5 poses (issue: "well under a second").

Run: .venv/bin/python benchmarks/bench_mechanism.py
"""

import time

import numpy as np
from _machine import describe

from wavegrity.mechanism import XFrame, forward_position, forward_velocity, reverse_position, reverse_velocity


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main(n=100_000):
    frame = XFrame(3.0, 4.5, 1.5)
    rng = np.random.default_rng(0)
    x, z = rng.uniform(1, 3.5, n), rng.uniform(1.5, 4, n)
    phi = np.radians(rng.uniform(160, 200, n))
    xd, zd, pd = rng.normal(size=(3, n))
    state = reverse_position(frame, x, z, phi)
    rates = reverse_velocity(frame, state, xd, zd, pd)
    stages = {
        "reverse position": lambda: reverse_position(frame, x, z, phi),
        "forward position": lambda: forward_position(frame, state.s2, state.s5, state.theta1),
        "reverse velocity": lambda: reverse_velocity(frame, state, xd, zd, pd),
        "forward velocity": lambda: forward_velocity(frame, state, rates.v2, rates.v5, rates.omega1),
    }
    print(f"machine: {describe()}")
    print(f"poses: {n}")
    total = 0.0
    for name, fn in stages.items():
        t = best_of(fn)
        total += t
        print(f"  {name:<18} {t * 1e3:8.1f} ms")
    print(f"  {'all four':<18} {total * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
