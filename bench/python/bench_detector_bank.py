#!/usr/bin/env python3
"""Speed of unstuck.DetectorBank.observe() against the spec written as plain numpy.

    python bench/python/bench_detector_bank.py [--agents 4096] [--sensors 3] [--repeats 2000]

Times one observe() of N agents x M sensors, on a stream that moves through every case of the
detectors (held still, oscillating, noisy, occasional rewards), for: the C++ bank returning new
arrays, the bank writing into arrays given with out=, and tests/python/reference.py's
ReferenceBank (the tests' oracle: the detectors as vectorised numpy, one operation per step over
all agents). Each timing is the minimum and the median over `repeats` batches of `inner` calls on one thread (the minimum is the least
disturbed by other processes; the median says how disturbed the machine was). Both banks are
checked to agree bit for bit on the stream first.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

import unstuck

# The tests' numpy oracle (tests/python/reference.py), not part of the installed package.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests",
                                "python"))
from reference import ReferenceBank  # noqa: E402


def stream(n: int, m: int, steps: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    value = rng.uniform(-1, 1, (n, m))
    period = 12.0 + (np.arange(n) % 5)
    for k in range(steps):
        regime = (k // 60 + np.arange(n)) % 4
        wave = np.sin(2 * np.pi * k / period[:, None] + np.arange(m)[None, :])
        value = np.where((regime == 1)[:, None], wave, value)
        value = np.where((regime == 2)[:, None], value + rng.uniform(0, 2e-3, (n, m)), value)
        value = np.where((regime == 3)[:, None], rng.uniform(-1, 1, (n, m)), value)
        u = rng.random(n)
        reward = np.where(u < 0.01, 1.0, np.where(u < 0.015, -0.5, 0.0))
        yield np.ascontiguousarray(value), reward


def timed(call, samples, repeats: int, inner: int) -> tuple[float, float]:
    times = []
    for r in range(repeats):
        s, w = samples[r % len(samples)]
        t0 = time.perf_counter_ns()
        for _ in range(inner):
            call(s, w)
        times.append((time.perf_counter_ns() - t0) / inner / 1e3)
    times.sort()
    return times[0], times[len(times) // 2]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--agents", type=int, default=4096)
    ap.add_argument("--sensors", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=2000, help="timed batches (default 2000)")
    ap.add_argument("--inner", type=int, default=5, help="calls per batch (default 5)")
    args = ap.parse_args(argv)
    n, m = args.agents, args.sensors
    if n < 1 or m < 1 or args.repeats < 1 or args.inner < 1:
        ap.error("every count must be at least 1")
    params = unstuck.DetectorParams()
    samples = list(stream(n, m, 240))

    # Agreement first: the same bits from both, step by step.
    bank, ref = unstuck.DetectorBank(n, m, params), ReferenceBank(n, m, params)
    for s, w in samples:
        for a, b in zip(bank.observe(s, w), ref.observe(s, w)):
            if not np.array_equal(a.view(np.uint64), b.view(np.uint64)):
                print("the C++ bank and the numpy reference disagree", file=sys.stderr)
                return 1

    out = (np.empty(n), np.empty(n), np.empty(n))
    bank_new = timed(lambda s, w: bank.observe(s, w), samples, args.repeats, args.inner)
    bank_out = timed(lambda s, w: bank.observe(s, w, out=out), samples, args.repeats, args.inner)
    ref_reps = max(1, args.repeats // 10)
    numpy_ref = timed(lambda s, w: ref.observe(s, w), samples, ref_reps, args.inner)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{n} agents x {m} sensors, kernel {bank.kernel}; numpy {np.__version__}, Python "
          f"{platform.python_version()}, {platform.machine()}, load average {load:.2f}")
    print(f"{'observe()':<34}{'min [us]':>10}{'median [us]':>13}")
    print(f"{'DetectorBank, new arrays':<34}{bank_new[0]:>10.1f}{bank_new[1]:>13.1f}")
    print(f"{'DetectorBank, out=':<34}{bank_out[0]:>10.1f}{bank_out[1]:>13.1f}")
    print(f"{'numpy reference (the spec)':<34}{numpy_ref[0]:>10.1f}{numpy_ref[1]:>13.1f}")
    print(f"speed-up over numpy: {numpy_ref[0] / bank_new[0]:.0f}x (min), "
          f"{numpy_ref[1] / bank_new[1]:.0f}x (median)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
