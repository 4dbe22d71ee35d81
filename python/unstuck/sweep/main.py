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
import threading
import time
from typing import Any, Callable, Dict, List, Optional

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
    p.add_argument("--yes", action="store_true",
                   help=f"run a design of more than {_limits['sweep_jobs']:,} jobs (refused "
                        f"without it)")
    p.add_argument("--resume", action="store_true",
                   help="complete the sweep in DIR: skip the jobs whose shard is there")
    p.add_argument("--dask-env", action="store_true",
                   help="print the `export DASK_...=...` lines that give a scheduler and "
                        "workers started by hand the embedded cluster's Dask settings, and "
                        "exit (docs/sweeps.md)")
    return p


def _log(message: str) -> None:
    print(f"unstuck.sweep: {message}", file=sys.stderr, flush=True)


class SweepError(RuntimeError):
    """A sweep that did not finish: jobs failed (``failed``: (job id, error) pairs) or the
    workers run another build. The finished jobs' shards stay in ``out``; ``resume=True``
    completes the sweep."""

    def __init__(self, message: str, failed=()):
        super().__init__(message)
        self.failed = list(failed)


def _spec_of(spec: Any):
    """A Spec from a path (str or os.PathLike) of a TOML spec, or from a dict of its keys."""
    from .spec import Spec, parse_spec
    if isinstance(spec, Spec):
        return spec
    if isinstance(spec, dict):
        return parse_spec(spec, "<dict>", _toml_text(spec))
    if isinstance(spec, (str, os.PathLike)):
        return load_spec(os.fspath(spec))
    raise TypeError(f"spec: expected the path of a sweep spec (str or os.PathLike) or a dict of "
                    f"its keys, got {type(spec).__name__}")


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}"
                                for k, x in v.items()) + " }"
    return json.dumps(str(v))


def _toml_text(doc: Dict[str, Any]) -> str:
    """A dict spec as the TOML text written to DIR/spec.toml (seeds beyond TOML's 64-bit signed
    integers are written as they are: such a file records, it does not load)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in doc.items() if k != "parameters"]
    if isinstance(doc.get("parameters"), dict):
        lines.append("[parameters]")
        lines += [f"{json.dumps(str(k))} = {_toml_value(v)}" for k, v in doc["parameters"].items()]
    return "\n".join(lines) + "\n"


def run(spec: Any, out: Any = None, *, workers: Optional[int] = None,
        scheduler: Optional[str] = None, resume: bool = False, command: str = "",
        log: Optional[Callable[[str], None]] = None, yes: bool = False):
    """Runs a sweep (docs/sweeps.md) and returns its results as a pandas DataFrame: the rows of
    results.parquet, one per (variant, seed, condition), seeds as uint64.

    Args:
        spec: the path of a sweep spec (a TOML file; str or os.PathLike), or a dict of the
            same keys (``{"design": "grid", "parameters": {"body.k_v": [1.0, 1.5]}, ...}``).
        out: the output directory (shards/, results.parquet, sensitivity.json, sweep.html,
            figures/, timing.json, spec.toml). Default None: a temporary one, removed once the
            results are read.
        workers: worker processes of the embedded Dask cluster (default: one per core).
        scheduler: the address of a Dask scheduler to run on instead (tcp://host:8786).
        resume: complete the sweep in ``out``, skipping the jobs whose shard is there.
        command: the command line recorded in sensitivity.json and sweep.html (default: the
            ``python -m unstuck.sweep`` command that makes the same results).
        log: where the progress and notes go (default: lines on stderr).
        yes: run a design of more jobs than the shared limit (unstuck/limits.hpp: 100,000),
            which is refused (ValueError) without it.

    Raises:
        SpecError (a ValueError): a bad spec, naming the file (or ``<dict>``) and the key;
        nothing is written. TypeError / ValueError for a bad argument, FileExistsError for an
        ``out`` that holds another sweep's shards (without ``resume``) or is not a directory.
        SweepError: jobs failed, or the workers run another build (the finished jobs' shards
        stay for ``resume``). OSError: the scheduler cannot be reached. KeyboardInterrupt: the
        sweep was interrupted (the finished jobs' shards stay).

    Warns:
        SensitivityWarning: a sobol or morris design's samples are too few for intervals as
        narrow as the analysis asks (``unstuck.sweep.analysis.SOBOL_HALF_WIDTH``), with the
        samples that would narrow them.
    """
    return _checked_run(spec, out, workers, scheduler, resume, command, log or _log, "", yes)


def _checked_run(spec, out, workers, scheduler, resume, command, log, flag: str,
                 yes: bool = False):
    """run() with its arguments checked; errors name them as `flag` + name (the command line's
    "--workers", the API's "workers")."""
    spec = _spec_of(spec)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)):
        raise TypeError(f"{flag}workers: expected an int or None, got {type(workers).__name__}")
    if workers is not None and workers < 1:
        raise ValueError(f"{flag}workers: expected a number >= 1, got {workers}")
    if scheduler is not None and not isinstance(scheduler, str):
        raise TypeError(f"{flag}scheduler: expected an address str or None, got "
                        f"{type(scheduler).__name__}")
    if workers is not None and scheduler:
        raise ValueError(f"{flag}workers: not with {flag}scheduler (the cluster has its "
                         f"workers)")
    if out is None:
        import tempfile
        with tempfile.TemporaryDirectory(prefix="unstuck-sweep-") as tmp:
            return _run(spec, os.path.join(tmp, "out"), workers, scheduler, False, command, log,
                        flag, yes)
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"{flag}out: expected a directory path (str or os.PathLike) or None, got "
                        f"{type(out).__name__}")
    return _run(spec, os.fspath(out), workers, scheduler, bool(resume), command, log, flag, yes)


def _run(spec, out: str, workers, scheduler, resume: bool, command: str, log, flag: str,
         yes: bool = False):
    from . import analysis, engine
    if os.path.exists(out) and not os.path.isdir(out):
        raise FileExistsError(f"{flag}out: {out} exists and is not a directory")
    # The size of the design, before any of it is made: a spec of 10^7 jobs once held a
    # gigabyte for minutes without a word.
    n_jobs = spec.job_count()
    if n_jobs > _limits["sweep_jobs"] and not yes:
        raise ValueError(f"{spec.path}: the {spec.design} design has {n_jobs:,} jobs "
                         f"({spec.variant_count():,} variants x {len(spec.bases())} arenas x "
                         f"{len(spec.seeds)} seeds), more than the {_limits['sweep_jobs']:,} a "
                         f"sweep runs unconfirmed: pass {flag}yes{'' if flag else '=True'} to "
                         f"run them all")
    shards = os.path.join(out, "shards")
    if not resume and os.path.isdir(shards) and any(os.scandir(shards)):
        raise FileExistsError(f"{flag}out: {out} holds a sweep's shards; {flag}resume to "
                              f"complete it, or another {flag}out")
    log(f"{n_jobs:,} jobs to prepare")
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
        raise ValueError(f"{flag}out: {out}: cannot write there ({e.strerror or e})") from e
    unique = list({j["id"]: j for j in jobs}.values())
    # A shard is taken only if it is its job's (a copied, truncated or foreign one runs again).
    done = engine.finished_jobs(out, spec, unique, log)
    done_before = len(done)
    n_variants = len({j["variant"] for j in jobs})
    arenas = f"{len(spec.arenas)} {spec.family} arenas x " if spec.arenas else ""
    log(f"{spec.design} design: {n_variants} variants x {arenas}{len(spec.seeds)} seeds = "
        f"{len(unique)} "
        f"jobs of {len(spec.conditions)} conditions x {spec.trials} trials"
        + (f" ({len(jobs) - len(unique)} variant-seed pairs repeat another's settings)"
           if len(unique) < len(jobs) else "")
        + (f"; {done_before} finished before" if done_before else ""))

    # SIGINT (in the main thread): stop, keep the shards, raise KeyboardInterrupt. The first
    # one raises in the main thread; one that comes while the cluster is being closed (after
    # the last job, say) is remembered, and then too the sweep stops without assembling.
    interrupted = False
    client = cluster = None
    start = time.perf_counter()
    signals = {"count": 0, "raise": True}

    def on_sigint(signum, frame):
        signals["count"] += 1
        if signals["raise"] and signals["count"] == 1:
            raise KeyboardInterrupt

    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, on_sigint) if main_thread else None
    try:
        if done_before < len(unique):
            try:
                client, cluster = engine.connect(workers, scheduler)
            except (ValueError, TypeError) as e:  # an address Dask cannot parse
                raise ValueError(f"{flag}scheduler: expected an address such as "
                                 f"tcp://host:8786, got {scheduler!r} ({e})") from e
            n_workers = len(client.scheduler_info()["workers"])
            log(f"{'cluster ' + scheduler if scheduler else 'local cluster'}: "
                f"{n_workers} workers")
            problem = engine.check_workers(client)
            if problem:
                raise SweepError(problem)
            if n_workers == 0:
                log("no workers yet: the jobs wait for them to join (each worker's build is "
                    "checked by its first job)")
            progress = engine.Progress(len(unique), done_before)
            jobs_start = time.perf_counter()
            outcome = engine.run_jobs(out, spec, jobs, client, progress, log, done=done)
            outcome["wall"] = time.perf_counter() - jobs_start
            n_workers = max(n_workers, outcome["workers"])
        else:
            n_workers, outcome = 0, {"failed": [], "seconds": 0.0, "wall": 0.0}
    except KeyboardInterrupt:
        interrupted = True
    except OSError as e:
        raise OSError(f"{flag + 'scheduler ' + scheduler if scheduler else 'local cluster'}: "
                      f"{e}") from e
    finally:
        signals["raise"] = False
        _close(client, cluster)
        if main_thread:
            signal.signal(signal.SIGINT, previous)
    interrupted = interrupted or signals["count"] > 0
    wall = time.perf_counter() - start
    kept = sum(os.path.exists(engine.shard_path(out, j)) for j in unique)
    again = (f"python -m unstuck.sweep {shlex.quote(spec.path)} --out {shlex.quote(out)} "
             f"--resume" if spec.path != "<dict>" else "unstuck.sweep.run(..., resume=True)")
    if interrupted:
        log(f"interrupted: {kept} of {len(unique)} jobs finished, their shards kept in "
            f"{shards}; {again} completes it")
        raise KeyboardInterrupt
    if outcome["failed"]:
        raise SweepError(f"{len(outcome['failed'])} jobs failed; {kept} of {len(unique)} "
                         f"finished, kept in {shards}; {again} runs the rest",
                         [(j["id"], what) for j, what in outcome["failed"]])
    frame = engine.assemble(out, spec, jobs)
    command = command or (f"python -m unstuck.sweep {shlex.quote(spec.path)} --out "
                          f"{shlex.quote(out)}" if spec.path != "<dict>" else
                          "unstuck.sweep.run({...})")
    sens = None
    if spec.design in ("sobol", "morris"):
        sens = analysis.sensitivity(spec, frame)
        sens["command"] = command
        for w in sens["warnings"]:
            log(f"warning: {w['message']}")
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
    log(f"{len(unique) - done_before} jobs in {wall:.1f} s ({outcome['seconds']:.1f} s of trials "
        f"on {n_workers} workers); results: {os.path.join(out, 'results.parquet')}")
    return frame


def sweep(spec_path: str, out: str, workers: Optional[int] = None,
          scheduler: Optional[str] = None, resume: bool = False, command: str = "",
          yes: bool = False) -> int:
    """The command line's sweep: `run` with its errors as exit statuses (see the module's
    docstring) and messages on stderr."""
    import warnings

    from .analysis import SensitivityWarning
    try:
        with warnings.catch_warnings():
            # The log has them already (as "warning: ..." lines).
            warnings.simplefilter("ignore", SensitivityWarning)
            _checked_run(spec_path, out, workers, scheduler, resume, command, _log, "--", yes)
    except (SpecError, FileExistsError, TypeError, ValueError) as e:
        _log(f"error: {e}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except SweepError as e:
        _log(f"error: {e}" if not e.failed else str(e))
        return 1
    except OSError as e:
        _log(f"error: {e}")
        return 1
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
