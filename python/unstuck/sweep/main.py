"""The command: python -m unstuck.sweep SPEC.toml --out DIR [--workers N] [--scheduler ADDRESS]
[--resume], or --dask-env alone (the Dask settings for a cluster started by hand). Exit status 0
when every job finished and the outputs are written, 1 when a job failed (its error is printed;
the finished jobs' shards stay for --resume), 2 for a bad spec or argument (nothing written),
130 after SIGINT (the finished jobs' shards stay)."""

from __future__ import annotations

import argparse
import json
import os
import shlex
import signal
import sys
import time
from typing import List, Optional

from unstuck._unstuck import _limits

from .spec import SpecError, load_spec

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


class _Usage(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise _Usage(message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m unstuck.sweep",
                description="Run a sweep of scenario settings (docs/sweeps.md).")
    p.add_argument("spec", metavar="SPEC.toml", nargs="?", help="the sweep specification")
    p.add_argument("--out", metavar="DIR",
                   help="output directory: shards/, results.parquet, sensitivity.json, "
                        "sweep.html (required)")
    p.add_argument("--workers", metavar="N", type=int, default=None,
                   help="worker processes of the embedded Dask cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run on the Dask cluster of this scheduler (tcp://host:8786) instead")
    p.add_argument("--resume", action="store_true",
                   help="complete the sweep in DIR: skip the jobs whose shard is there (and is "
                        "the job's)")
    p.add_argument("--yes", action="store_true",
                   help=f"run a design of more than {_limits['sweep_jobs']:,} jobs (refused "
                        f"without it)")
    p.add_argument("--dask-env", action="store_true",
                   help="print the `export DASK_...=...` lines that give a scheduler and "
                        "workers started by hand the embedded cluster's Dask settings, and "
                        "exit (docs/sweeps.md)")
    return p


def _log(message: str) -> None:
    print(f"unstuck.sweep: {message}", file=sys.stderr, flush=True)


def sweep(spec_path: str, out: str, workers: Optional[int] = None,
          scheduler: Optional[str] = None, resume: bool = False, command: str = "",
          yes: bool = False) -> int:
    """Runs the sweep; returns the exit status (see the module's docstring)."""
    try:
        spec = load_spec(spec_path)
    except SpecError as e:
        _log(f"error: {e}")
        return EXIT_BAD_INPUT
    from . import analysis, engine
    if workers is not None and workers < 1:
        _log(f"error: --workers: expected a number >= 1, got {workers}")
        return EXIT_BAD_INPUT
    if workers is not None and scheduler:
        _log("error: --workers: not with --scheduler (the cluster has its workers)")
        return EXIT_BAD_INPUT
    if os.path.exists(out) and not os.path.isdir(out):
        _log(f"error: --out: {out} exists and is not a directory")
        return EXIT_BAD_INPUT
    # The size of the design, before any of it is made: a spec of 10^7 jobs once held a
    # gigabyte for minutes without a word.
    n_jobs = spec.job_count()
    if n_jobs > _limits["sweep_jobs"] and not yes:
        _log(f"error: {spec_path}: the {spec.design} design has {n_jobs:,} jobs "
             f"({spec.variant_count():,} variants x {len(spec.bases())} arenas x "
             f"{len(spec.seeds)} seeds), more than the {_limits['sweep_jobs']:,} a sweep runs "
             f"unconfirmed: pass --yes to run them all")
        return EXIT_BAD_INPUT
    shards = os.path.join(out, "shards")
    if not resume and os.path.isdir(shards) and any(os.scandir(shards)):
        _log(f"error: --out: {out} holds a sweep's shards; --resume to complete it, or another "
             f"--out")
        return EXIT_BAD_INPUT
    _log(f"{n_jobs:,} jobs to prepare")
    jobs = engine.jobs_of(spec)
    try:
        os.makedirs(shards, exist_ok=True)
        # The outputs of an earlier, finished run of this DIR go: DIR holds one sweep's
        # results. Only the figures a sweep draws: anything else in DIR/figures is the user's.
        for name in ("results.parquet", "sensitivity.json", "sweep.html", "timing.json"):
            path = os.path.join(out, name)
            if os.path.exists(path):
                os.unlink(path)
        figures = os.path.join(out, "figures")
        for name in os.listdir(figures) if os.path.isdir(figures) else []:
            path = os.path.join(figures, name)
            if name.startswith("sensitivity-") and name.endswith(".svg") and os.path.isfile(path):
                os.unlink(path)
        engine.write_text_atomically(os.path.join(out, "spec.toml"), spec.text)
    except OSError as e:
        _log(f"error: --out: {out}: cannot write there ({e.strerror or e})")
        return EXIT_BAD_INPUT
    unique = list({j["id"]: j for j in jobs}.values())
    # A shard is taken only if it is its job's (a copied, truncated or foreign one runs again).
    done = engine.finished_jobs(out, spec, unique, _log)
    done_before = len(done)
    n_variants = len({j["variant"] for j in jobs})
    arenas = f"{len(spec.arenas)} {spec.family} arenas x " if spec.arenas else ""
    _log(f"{spec.design} design: {n_variants} variants x {arenas}{len(spec.seeds)} seeds = "
         f"{len(unique)} "
         f"jobs of {len(spec.conditions)} conditions x {spec.trials} trials"
         + (f" ({len(jobs) - len(unique)} variant-seed pairs repeat another's settings)"
            if len(unique) < len(jobs) else "")
         + (f"; {done_before} finished before" if done_before else ""))

    # SIGINT: stop, keep the shards, exit 130. The first one raises KeyboardInterrupt in the
    # main thread; one that comes while the cluster is being closed (after the last job, say) is
    # remembered, and then too the sweep stops without assembling its results.
    interrupted = False
    client = cluster = None
    start = time.perf_counter()
    signals = {"count": 0, "raise": True}

    def on_sigint(signum, frame):
        signals["count"] += 1
        if signals["raise"] and signals["count"] == 1:
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        if done_before < len(unique):
            try:
                client, cluster = engine.connect(workers, scheduler)
            except (ValueError, TypeError) as e:  # an address Dask cannot parse
                _log(f"error: --scheduler: expected an address such as tcp://host:8786, got "
                     f"{scheduler!r} ({e})")
                return EXIT_BAD_INPUT
            n_workers = len(client.scheduler_info()["workers"])
            _log(f"{'cluster ' + scheduler if scheduler else 'local cluster'}: "
                 f"{n_workers} workers")
            problem = engine.check_workers(client)
            if problem:
                _log(f"error: {problem}")
                return 1
            if n_workers == 0:
                _log("no workers yet: the jobs wait for them to join (each worker's build is "
                     "checked by its first job)")
            progress = engine.Progress(len(unique), done_before)
            jobs_start = time.perf_counter()
            outcome = engine.run_jobs(out, spec, jobs, client, progress, _log, done=done)
            outcome["wall"] = time.perf_counter() - jobs_start
            n_workers = max(n_workers, outcome["workers"])
        else:
            n_workers, outcome = 0, {"failed": [], "seconds": 0.0, "wall": 0.0}
    except KeyboardInterrupt:
        interrupted = True
    except OSError as e:
        _log(f"error: {'--scheduler ' + scheduler if scheduler else 'local cluster'}: {e}")
        return 1
    finally:
        signals["raise"] = False
        _close(client, cluster)
        signal.signal(signal.SIGINT, previous)
    interrupted = interrupted or signals["count"] > 0
    wall = time.perf_counter() - start
    kept = sum(os.path.exists(engine.shard_path(out, j)) for j in unique)
    again = f"python -m unstuck.sweep {shlex.quote(spec_path)} --out {shlex.quote(out)} --resume"
    if interrupted:
        _log(f"interrupted: {kept} of {len(unique)} jobs finished, their shards kept in {shards}; "
             f"{again} completes it")
        return EXIT_INTERRUPTED
    if outcome["failed"]:
        _log(f"{len(outcome['failed'])} jobs failed; {kept} of {len(unique)} finished, kept in "
             f"{shards}; {again} runs the rest")
        return 1
    frame = engine.assemble(out, spec, jobs)
    command = command or f"python -m unstuck.sweep {shlex.quote(spec_path)} --out {shlex.quote(out)}"
    sens = None
    if spec.design in ("sobol", "morris"):
        sens = analysis.sensitivity(spec, frame)
        sens["command"] = command
        text = json.dumps(sens, indent=2) + "\n"
        engine.write_text_atomically(os.path.join(out, "sensitivity.json"), text)
        os.makedirs(os.path.join(out, "figures"), exist_ok=True)
        for name, svg in analysis.figures(spec, sens).items():
            engine.write_text_atomically(os.path.join(out, "figures", name), svg)
    page = analysis.page(spec, frame, sens, command)
    engine.write_text_atomically(os.path.join(out, "sweep.html"), page)
    # wall_seconds: the whole sweep, cluster start included; jobs_wall_seconds: from the first
    # job submitted to the last result; job_seconds: the jobs' own time in unstuck.reproduce.
    timing = {"wall_seconds": wall, "jobs_wall_seconds": outcome["wall"],
              "job_seconds": outcome["seconds"],
              "jobs_run": len(unique) - done_before, "workers": n_workers}
    engine.write_text_atomically(os.path.join(out, "timing.json"),
                                 json.dumps(timing, indent=2) + "\n")
    _log(f"{len(unique) - done_before} jobs in {wall:.1f} s ({outcome['seconds']:.1f} s of trials "
         f"on {n_workers} workers); results: {os.path.join(out, 'results.parquet')}")
    return 0


def _close(client, cluster) -> None:
    # SIGINT meanwhile is only counted (sweep()'s handler): closing always finishes.
    try:
        if client is not None:
            client.close(timeout=10)
        if cluster is not None:
            cluster.close(timeout=10)
    except Exception:  # noqa: BLE001 (the sweep's outcome is decided; this is tidying up)
        pass


def main(argv: Optional[List[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    try:
        args = _parser().parse_args(argv)
        if args.dask_env:
            if args.spec or args.out or args.workers or args.scheduler or args.resume:
                raise _Usage("--dask-env: takes no spec and no other option")
        elif not args.spec:
            raise _Usage("the following arguments are required: SPEC.toml")
        elif not args.out:
            raise _Usage("the following arguments are required: --out")
    except _Usage as e:
        _log(f"error: {e}")
        return EXIT_BAD_INPUT
    if args.dask_env:
        from . import engine
        for name, value in engine.dask_environment().items():
            print(f"export {name}={shlex.quote(value)}")
        return 0
    try:
        return sweep(args.spec, args.out, args.workers, args.scheduler, args.resume,
                     # The command that makes these results: a resumed sweep's are an
                     # uninterrupted one's.
                     command="python -m unstuck.sweep " + shlex.join(
                         [a for a in argv if a != "--resume"]), yes=args.yes)
    except KeyboardInterrupt:  # outside the jobs (reading the spec, assembling: atomic writes)
        _log("interrupted")
        return EXIT_INTERRUPTED
