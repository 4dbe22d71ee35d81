#!/usr/bin/env python3
"""A Dask cluster of SLURM jobs for `python -m unstuck.sweep --scheduler` (docs/sweeps.md, "On
a cluster").

Run from a login node, in the venv that has the package (`pip install ".[slurm]"`), and leave it
running while the sweep runs:

    python examples/sweeps/slurm_cluster.py --jobs 8 --cores 32 --memory 64GB \\
        --walltime 02:00:00 --queue compute --python /shared/venv/bin/python \\
        --prologue "module load gcc" --wait-for 256 --address-file cluster.address

It checks the job script with `sbatch --test-only` (a partition, account, time or memory that
SLURM refuses: exit status 2 with sbatch's message, nothing submitted), starts a dask-jobqueue
SLURMCluster (the scheduler in this process), submits `--jobs` batch jobs of `--processes`
single-threaded workers each (`--processes` defaults to `--cores`: a sweep job is one thread),
prints the scheduler's address on stdout (and writes it to `--address-file`) once `--wait-for`
workers have joined, then keeps the cluster up until stdin closes or a line is read from it, or
until SIGINT, SIGTERM or SIGHUP; closing it cancels the jobs. Progress (jobs submitted, workers
joined) goes to stderr.

Every `--check-every` seconds it scales the cluster to `--jobs` again: a job that SLURM cancelled,
pre-empted or timed out after its workers had joined is then replaced by a new one (15 s after
the workers left: distributed's `deploy.lost-worker-timeout`). dask-jobqueue's `scale` alone
does not do that: the cluster only shrinks. A job that ends before its workers join (a wrong
`--python`, say) is not replaced; its output is in `--log-directory`.

The scheduler and the workers get the sweep's own Dask settings (unstuck.sweep.engine.QUIET: one
job per worker at a time, no work stealing, no profiler; the workers through environment
variables exported in the job script), as the embedded cluster of `--workers N` has them.
"""

from __future__ import annotations

import argparse
import os
import shlex
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Dict, List, Optional

try:
    import dask
    import dask.utils
    from dask_jobqueue import SLURMCluster

    from unstuck.sweep.engine import QUIET, dask_environment
except ImportError as e:
    sys.exit(f"slurm_cluster: error: {e}: install the package with its slurm extra, "
             f"pip install \".[slurm]\" (docs/sweeps.md)")


def _log(message: str) -> None:
    print(f"slurm_cluster: {time.strftime('%H:%M:%S')} {message}", file=sys.stderr, flush=True)


def _integer_from(low: int):
    """An argparse type: an integer >= low."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < low:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
        return value
    return parse


_positive_int, _count = _integer_from(1), _integer_from(0)


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds > 0, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected seconds > 0, got {text!r}")
    return value


def parse_args(argv: List[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="slurm_cluster.py",
        description="A Dask cluster of SLURM jobs for python -m unstuck.sweep --scheduler.")
    p.add_argument("--jobs", type=_positive_int, default=1,
                   help="SLURM batch jobs to keep running (default 1)")
    p.add_argument("--cores", type=_positive_int, default=1,
                   help="cores of each job (sbatch --cpus-per-task; default 1)")
    p.add_argument("--processes", type=_positive_int, default=None,
                   help="worker processes of each job (default: --cores, one thread each)")
    p.add_argument("--memory", default="2GB",
                   help="memory of each job (sbatch --mem), shared by its workers (default 2GB)")
    p.add_argument("--walltime", default="01:00:00",
                   help="time limit of each job (sbatch -t; default 01:00:00)")
    p.add_argument("--queue", default=None, help="partition (sbatch -p; default: the site's)")
    p.add_argument("--account", default=None, help="account (sbatch -A)")
    p.add_argument("--python", default=sys.executable,
                   help="the workers' Python, with the same unstuck build (default: this one)")
    p.add_argument("--prologue", action="append", default=[], metavar="LINE",
                   help="a line of the job script before the workers start (repeatable), "
                        "e.g. 'module load gcc'")
    p.add_argument("--directive", action="append", default=[], metavar="OPTION",
                   help="an extra #SBATCH option (repeatable), e.g. '--qos=normal'")
    p.add_argument("--interface", default=None,
                   help="network interface of the scheduler and workers (e.g. ib0)")
    p.add_argument("--job-name", default="unstuck-worker", help="sbatch -J (default %(default)s)")
    p.add_argument("--log-directory", default=None,
                   help="where the jobs' output files go (default: sbatch's, the current "
                        "directory)")
    p.add_argument("--wait-for", type=_count, default=0, metavar="N",
                   help="print the address only once N workers have joined (default 0)")
    p.add_argument("--address-file", default=None, metavar="FILE",
                   help="also write the address to FILE (removed when the cluster stops)")
    p.add_argument("--check-every", type=_seconds, default=5.0, metavar="SECONDS",
                   help="how often to replace jobs that ended (default 5)")
    p.add_argument("--ignore-stdin", action="store_true",
                   help="run until a signal only (for running in the background)")
    args = p.parse_args(argv)
    if args.processes is None:
        args.processes = args.cores
    if args.cores % args.processes:
        p.error(f"--processes: {args.processes} does not divide --cores {args.cores}")
    if args.wait_for > args.jobs * args.processes:
        p.error(f"--wait-for: {args.wait_for} is more than the {args.jobs * args.processes} "
                f"workers of --jobs {args.jobs} x --processes {args.processes}")
    try:
        if dask.utils.parse_bytes(args.memory) <= 0:
            raise ValueError
    except (ValueError, TypeError):
        p.error(f"--memory: expected a size like 2GB, got {args.memory!r}")
    return args


def check_job_script(cluster) -> Optional[str]:
    """None if SLURM would accept the cluster's job script (`sbatch --test-only`: nothing is
    submitted), else sbatch's complaint."""
    with tempfile.NamedTemporaryFile("w", suffix=".sh", delete=False) as f:
        f.write(cluster.job_script())
    try:
        p = subprocess.run(["sbatch", "--test-only", f.name], capture_output=True, text=True)
    except OSError as e:
        return f"cannot run sbatch ({e})"
    finally:
        os.remove(f.name)
    if p.returncode != 0:
        return " ".join((p.stderr + p.stdout).split()) or f"sbatch exit status {p.returncode}"
    return None


def _write_atomically(path: str, text: str) -> None:
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv: List[str]) -> int:
    args = parse_args(argv)
    stop = threading.Event()

    def on_signal(signum, frame):
        stop.set()

    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, on_signal)
    if not args.ignore_stdin:
        def read_stdin():
            sys.stdin.readline()  # a line, or EOF
            stop.set()
        threading.Thread(target=read_stdin, daemon=True).start()

    with dask.config.set(QUIET):
        cluster = SLURMCluster(
            cores=args.cores, processes=args.processes, memory=args.memory,
            walltime=args.walltime, queue=args.queue, account=args.account,
            python=args.python, interface=args.interface, job_name=args.job_name,
            log_directory=args.log_directory, job_extra_directives=args.directive,
            job_script_prologue=[*args.prologue, *(f"export {k}={shlex.quote(v)}" for k, v in
                                                   dask_environment().items())])
    wrote_address = False
    try:
        problem = check_job_script(cluster)
        if problem:
            _log(f"error: sbatch --test-only refuses the job script (see --queue, --account, "
                 f"--walltime, --memory, --cores, --directive): {problem}")
            return 2
        _log(f"scheduler {cluster.scheduler_address}; {args.jobs} jobs of {args.processes} "
             f"workers")
        jobs: Dict[str, str] = {}
        n_workers = 0

        def check() -> int:
            nonlocal jobs, n_workers
            cluster.scale(jobs=args.jobs)
            now = {name: str(job.job_id) for name, job in list(cluster.workers.items())
                   if job.job_id is not None}
            ended = sorted(set(jobs.values()) - set(now.values()))
            started = sorted(set(now.values()) - set(jobs.values()))
            if ended:
                _log(f"jobs ended: {' '.join(ended)}")
            if started:
                _log(f"jobs submitted: {' '.join(started)}")
            jobs = now
            workers = len(cluster.scheduler_info.get("workers", {}))
            if workers != n_workers:
                _log(f"workers: {workers} of {args.jobs * args.processes}")
                n_workers = workers
            return workers

        while check() < args.wait_for:
            if stop.wait(1.0):
                return 0
        print(cluster.scheduler_address, flush=True)
        if args.address_file:
            _write_atomically(args.address_file, cluster.scheduler_address + "\n")
            wrote_address = True
        while not stop.wait(args.check_every):
            check()
        return 0
    finally:
        _log("stopping the cluster (scancel of its jobs)")
        if wrote_address:
            try:
                os.remove(args.address_file)
            except OSError:
                pass
        cluster.close()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
