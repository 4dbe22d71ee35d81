#!/usr/bin/env python3
"""A/B of the sweep's own cost per job: one sweep spec run alternately by two builds of the
package, in one run (docs/sweeps.md, "Overhead and speed-up").

    python bench/python/bench_sweep_ab.py --base DIR [--spec SPEC.toml] [--workers 1]
        [--rounds 3]

`--base DIR` is a directory holding another build's `unstuck` package (a copy of a venv's
site-packages/unstuck, for instance from the previous main), put first on PYTHONPATH for the
"base" runs (its workers inherit it); the "this" runs use the package this interpreter imports.
The default spec is 300 jobs of 2 trials of 2,000 steps (a few milliseconds of simulation
each), so what is timed is the sweep itself: the scheduling, the results' way back and the
shards. Printed per run and as medians: the time from the first job submitted to the last
result (timing.json's jobs_wall_seconds), the jobs' own time, and the CPU time of the sweep's
main process (the client, which holds the scheduler and writes the shards; sampled with psutil
until it exits), whose start-up (imports, the cluster) is a fixed ~2 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import psutil

SPEC = """\
design = "random"
samples = 300
seeds = [1]
trials = 2
max_steps = 2000
conditions = ["stasis+cyclic"]
[parameters]
"detectors.gate.tau_sigma" = { low = 0.2, high = 0.6 }
"""


def one_sweep(spec: str, workers: int, pythonpath: str | None) -> tuple[float, float, float]:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out")
        p = subprocess.Popen([sys.executable, "-m", "unstuck.sweep", spec, "--out", out,
                              "--workers", str(workers)], env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
        proc, cpu = psutil.Process(p.pid), 0.0
        while p.poll() is None:
            try:
                t = proc.cpu_times()
                cpu = t.user + t.system
            except psutil.Error:
                pass
            time.sleep(0.05)
        stderr = p.stderr.read()
        if p.returncode != 0:
            raise SystemExit(f"the sweep failed (exit {p.returncode}):\n{stderr}")
        with open(os.path.join(out, "timing.json")) as f:
            t = json.load(f)
    return t["jobs_wall_seconds"], t["job_seconds"], cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--base", required=True, metavar="DIR",
                    help="a directory holding the other build's unstuck package")
    ap.add_argument("--spec", help="the sweep spec (default: 300 jobs of a few milliseconds)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    if not os.path.isdir(os.path.join(args.base, "unstuck")):
        ap.error(f"--base: {args.base} holds no unstuck package")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{os.cpu_count()} cores; {args.workers} workers")
    with tempfile.TemporaryDirectory() as tmp:
        spec = args.spec
        if spec is None:
            spec = os.path.join(tmp, "spec.toml")
            with open(spec, "w") as f:
                f.write(SPEC)
        runs: dict[str, list[tuple[float, float, float]]] = {"base": [], "this": []}
        for r in range(args.rounds):
            for name, path in (("base", args.base), ("this", None)):
                runs[name].append(one_sweep(spec, args.workers, path))
                wall, jobs, cpu = runs[name][-1]
                print(f"round {r + 1} {name}: jobs wall {wall:.2f} s (jobs' own {jobs:.2f} s), "
                      f"client CPU {cpu:.2f} s", flush=True)
    for name, v in runs.items():
        print(f"{name} (median of {args.rounds}): jobs wall "
              f"{statistics.median(x[0] for x in v):.2f} s, client CPU "
              f"{statistics.median(x[2] for x in v):.2f} s")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
