#!/usr/bin/env python3
"""Scheduling overhead and speed-up of python -m unstuck.sweep (docs/sweeps.md).

    python bench/python/bench_sweep.py [--jobs 16] [--trials 400] [--rounds 2]

A grid sweep of `jobs` jobs (stasis+cyclic, `trials` trials each: about a second or more of
simulation per job) is run three ways, `rounds` times in turn so that the machine's other load
falls on each alike:
  - in this process, the jobs one after another with the sweep's own job function and no Dask
    (the simulation time);
  - python -m unstuck.sweep --workers 1 (the same jobs through a one-worker LocalCluster);
  - python -m unstuck.sweep --workers 2.
The overhead is the one-worker sweep's time from the first job submitted to the last result
over the in-process time, minus 1; the speed-up the one-worker over the two-worker time (the
same span). Cluster start-up (a few seconds, once per sweep) is reported apart. The load
average is printed before and after: on a shared machine it says what the figures were
measured under. Since wall times mean little on a machine whose cores are taken by others,
the CPU time is counted too (getrusage: this process for the in-process jobs; the sweep's whole
process tree, client, scheduler and workers, for a sweep), less that of a sweep of one
one-step job (cluster start-up, imports, output): the CPU the sweep spends beyond the
simulation, which no load on the machine changes much.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from unstuck.sweep import engine
from unstuck.sweep.spec import load_spec


def spec_text(jobs: int, trials: int) -> str:
    values = ", ".join(repr(0.3 + 0.01 * i) for i in range(jobs))
    return (f'design = "grid"\nseeds = [1]\ntrials = {trials}\nmax_steps = 1000000\n'
            f'conditions = ["stasis+cyclic"]\n[parameters]\n'
            f'"detectors.gate.tau_sigma" = [{values}]\n')


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def self_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def sweep(spec: str, out: str, workers: int) -> dict:
    start = time.perf_counter()
    cpu = children_cpu()
    subprocess.run([sys.executable, "-m", "unstuck.sweep", spec, "--out", out, "--workers",
                    str(workers)], check=True, capture_output=True)
    total = time.perf_counter() - start
    with open(os.path.join(out, "timing.json")) as f:
        t = json.load(f)
    t["process_seconds"] = total
    t["cpu_seconds"] = children_cpu() - cpu
    return t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=16)
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{os.cpu_count()} cores")
    inproc, one, two = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "spec.toml")
        with open(path, "w") as f:
            f.write(spec_text(args.jobs, args.trials))
        spec = load_spec(path)
        jobs = engine.jobs_of(spec)
        tiny = os.path.join(tmp, "tiny.toml")
        with open(tiny, "w") as f:
            f.write(spec_text(1, 1).replace("max_steps = 1000000", "max_steps = 1"))
        fixed, inproc_cpu = [], []
        for r in range(args.rounds):
            fixed.append(sweep(tiny, os.path.join(tmp, f"tiny{r}"), 1)["cpu_seconds"])
            start, cpu = time.perf_counter(), self_cpu()
            seconds = [engine.run_job(j)["seconds"] for j in jobs]
            inproc.append(time.perf_counter() - start)
            inproc_cpu.append(self_cpu() - cpu)
            one.append(sweep(path, os.path.join(tmp, f"one{r}"), 1))
            two.append(sweep(path, os.path.join(tmp, f"two{r}"), 2))
            print(f"round {r + 1}: in-process {inproc[-1]:.2f} s (jobs {min(seconds):.2f}-"
                  f"{max(seconds):.2f} s each); 1 worker {one[-1]['jobs_wall_seconds']:.2f} s "
                  f"(+{one[-1]['process_seconds'] - one[-1]['jobs_wall_seconds']:.1f} s start-up"
                  f" and output); 2 workers {two[-1]['jobs_wall_seconds']:.2f} s", flush=True)
    a = statistics.median(inproc)
    b = statistics.median(t["jobs_wall_seconds"] for t in one)
    c = statistics.median(t["jobs_wall_seconds"] for t in two)
    print(f"{args.jobs} jobs of {args.trials} trials (median of {args.rounds} rounds): "
          f"in-process {a:.2f} s, 1 worker {b:.2f} s, 2 workers {c:.2f} s")
    print(f"scheduling overhead (1 worker / in-process - 1): {(b / a - 1) * 100:+.1f} %")
    print(f"speed-up, 2 workers over 1: {b / c:.2f}x")
    f = statistics.median(fixed)
    ic = statistics.median(inproc_cpu)
    for name, runs in (("1 worker", one), ("2 workers", two)):
        sc = statistics.median(t["cpu_seconds"] for t in runs)
        print(f"CPU: {name} sweep {sc:.2f} s - fixed cost {f:.2f} s (a one-step sweep) against "
              f"{ic:.2f} s in-process: overhead {((sc - f) / ic - 1) * 100:+.1f} %")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
