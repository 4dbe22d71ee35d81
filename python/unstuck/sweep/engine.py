"""Running a sweep's jobs on Dask and keeping their results: one Parquet shard per finished job
(DIR/shards/JOB.parquet, written by this process as results arrive, so the workers need no
shared file system), results.parquet assembled from the shards in the spec's order once all are
there."""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from typing import Any, Dict, List, Optional

import unstuck
from .._files import write_atomically, write_text_atomically  # noqa: F401 (used here and by main)

from .spec import Spec, job_id, variants

COLUMNS_AFTER_PARAMETERS = ["seed", "condition", "trials", "found_all", "mean_steps",
                            "median_steps", "sd_steps"]


class WorkerMismatch(RuntimeError):
    """A worker runs another build of unstuck than the sweep's client."""


def run_job(job: Dict[str, Any]) -> Dict[str, Any]:
    """One (variant, seed): exactly the trials of `unstuck reproduce --seed S --set K=V ...`
    (one thread: a worker is one core). Returns its rows and how long the trials took. With
    job["build"] (the client's worker_version()), a worker of another build refuses the job:
    a worker that joins mid-sweep is checked too."""
    if "build" in job and job["build"] != worker_version():
        import socket
        mine = worker_version()
        raise WorkerMismatch(
            f"the worker on {socket.gethostname()} (pid {os.getpid()}) runs unstuck "
            f"{mine['version']} (paper scenario {mine['scenario'][:12]}), the sweep "
            f"{job['build']['version']} ({job['build']['scenario'][:12]}): install the same "
            f"build on every worker")
    scenario = job["scenario"].copy()
    for key, value in job["settings"]:
        scenario.set(key, value)
    start = time.perf_counter()
    r = unstuck.reproduce(conditions=job["conditions"], seed=job["seed"], trials=job["trials"],
                          max_steps=job["max_steps"], scenario=scenario, lanes=job["lanes"],
                          threads=1, starts=job["starts"])
    seconds = time.perf_counter() - start
    rows = []
    for c in r["conditions"]:
        found = sorted(run["steps"] for run in c["runs"] if run["found_all"])
        median = float("nan")
        if found:
            n = len(found)
            median = float(found[n // 2]) if n % 2 else (found[n // 2 - 1] + found[n // 2]) / 2
        rows.append({"seed": job["seed"], "condition": c["name"], "trials": c["trials"],
                     "found_all": c["found_all"],
                     "mean_steps": math.nan if c["mean_steps"] is None else c["mean_steps"],
                     "median_steps": median,
                     "sd_steps": math.nan if c["sd_steps"] is None else c["sd_steps"]})
    return {"rows": rows, "seconds": seconds, "command": r["command"]}


def jobs_of(spec: Spec) -> List[Dict[str, Any]]:
    """Every job of the sweep, variant by variant, arena by arena (a family's), seed by seed."""
    out = []
    bases = spec.bases()
    for v, variant in enumerate(variants(spec)):
        for arena, scenario in bases:
            for seed in spec.seeds:
                out.append({"id": job_id(spec, variant, seed, scenario), "variant": v,
                            "values": variant, "settings": list(variant.items()), "seed": seed,
                            "arena": arena, "scenario": scenario,
                            "conditions": spec.conditions, "trials": spec.trials,
                            "max_steps": spec.max_steps, "starts": spec.starts,
                            "lanes": spec.lanes})
    return out


def _parameter_type(p):
    """A parameter's column type, the same in every shard: what pyarrow makes of all of a grid's
    values together (ints and floats: double), double for a sampled range."""
    import pyarrow as pa
    return pa.float64() if p.values is None else pa.array(p.values).type


def _table(spec: Spec, job: Dict[str, Any], rows: List[Dict[str, Any]]):
    """A job's shard, a pyarrow Table: its rows, with the job's id and its settings as columns,
    and for an arena family the arena's seed. (Two variants with the same settings, as a Morris
    design can draw, are one job: the variant number is added when the shards are assembled.)"""
    import pyarrow as pa
    n = len(rows)
    columns = {"job": pa.array([job["id"]] * n, pa.string())}
    for p in spec.parameters:
        columns[p.key] = pa.array([job["values"][p.key]] * n, _parameter_type(p))
    if spec.family is not None:
        columns["arena"] = pa.array([job["arena"]] * n, pa.uint64())
    types = {"seed": pa.uint64(), "condition": pa.string(), "trials": pa.int64(),
             "found_all": pa.int64(), "mean_steps": pa.float64(), "median_steps": pa.float64(),
             "sd_steps": pa.float64()}
    for c in COLUMNS_AFTER_PARAMETERS:
        columns[c] = pa.array([r[c] for r in rows], types[c])
    return pa.table(columns)


def shard_path(out: str, job: Dict[str, Any]) -> str:
    return os.path.join(out, "shards", job["id"] + ".parquet")


def write_shard(out: str, spec: Spec, job: Dict[str, Any], rows) -> None:
    import pyarrow.parquet as pq
    table = _table(spec, job, rows)
    write_atomically(shard_path(out, job), lambda p: pq.write_table(table, p))


def shard_problem(out: str, spec: Spec, job: Dict[str, Any]) -> Optional[str]:
    """None if the job's shard is there and holds that job's rows: its id, settings, seed, arena,
    conditions and trials, in the columns and types the sweep writes; else what is wrong with
    it ("missing" if there is none). A shard copied over another's, cut short or of another
    spec is found here rather than taken into the results."""
    path = shard_path(out, job)
    if not os.path.exists(path):
        return "missing"
    import pyarrow.parquet as pq
    try:
        table = pq.read_table(path)
    except Exception as e:  # noqa: BLE001 (pyarrow raises several kinds for a damaged file)
        return f"not a readable Parquet file ({type(e).__name__}: {e})"
    dummy = [{c: (job["seed"] if c == "seed" else name if c == "condition" else spec.trials
                  if c == "trials" else 0 if c == "found_all" else math.nan)
              for c in COLUMNS_AFTER_PARAMETERS} for name in spec.conditions]
    expected = _table(spec, job, dummy)
    if table.schema.names != expected.schema.names or table.schema != expected.schema:
        return f"columns {table.schema.names}, expected {expected.schema.names}"
    if table.num_rows != expected.num_rows:
        return f"{table.num_rows} rows, expected {expected.num_rows} (one per condition)"
    got = table.to_pydict()
    want = expected.to_pydict()
    for column in ["job", *(p.key for p in spec.parameters), "seed", "condition", "trials",
                   *(["arena"] if spec.family is not None else [])]:
        if got[column] != want[column]:
            return f"column {column} holds {got[column][:3]}, expected {want[column][:3]}"
    return None


def finished_jobs(out: str, spec: Spec, jobs: List[Dict[str, Any]], log) -> set:
    """The ids of the jobs whose shard is there and is theirs; each shard that is there but is
    not is named (its job runs again, and its shard is replaced)."""
    done = set()
    for j in jobs:
        problem = shard_problem(out, spec, j)
        if problem is None:
            done.add(j["id"])
        elif problem != "missing":
            log(f"shard {shard_path(out, j)} is not job {j['id']}'s ({problem}): the job runs "
                f"again")
    return done


def assemble(out: str, spec: Spec, jobs: List[Dict[str, Any]]):
    """results.parquet from the shards, in the jobs' order (so the same whatever ran them);
    returns it as a pandas DataFrame."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    shards: Dict[str, Any] = {}
    parts = []
    for j in jobs:
        if j["id"] not in shards:  # a job two variants share is read once
            shards[j["id"]] = pq.read_table(shard_path(out, j))
        part = shards[j["id"]]
        parts.append(part.add_column(0, "variant", pa.array([j["variant"]] * part.num_rows,
                                                            pa.int64())))
    table = pa.concat_tables(parts)
    write_atomically(os.path.join(out, "results.parquet"), lambda p: pq.write_table(table, p))
    return table.to_pandas()


class Progress:
    """Jobs done, running and failed, and the time left, on one line of a terminal (a line
    every 10 s elsewhere)."""

    def __init__(self, total: int, done_before: int, stream=sys.stderr):
        self.total, self.before, self.stream = total, done_before, stream
        self.tty = stream.isatty()
        self.start = time.monotonic()
        self.last = 0.0
        self.lock = threading.Lock()

    def show(self, done: int, running, failed: int, final: bool = False) -> None:
        """running: the count, or a function that gives (running, workers), asked only when
        the line is written; with no worker the line says it waits for them."""
        with self.lock:
            now = time.monotonic()
            if not final and now - self.last < (0.2 if self.tty else 10.0):
                return
            self.last = now
            workers = None
            if callable(running):
                running, workers = running()
            elapsed = now - self.start
            here = done - self.before
            left = self.total - done - failed
            eta = "-" if here == 0 else _clock(elapsed / here * left)
            line = (f"jobs {done}/{self.total} done, {running} running, {failed} failed, "
                    f"{_clock(elapsed)} elapsed, {eta} left"
                    + (", waiting for workers to join" if workers == 0 else ""))
            self._write(line, final)

    def _write(self, line: str, final: bool) -> None:
        if self.tty:
            self.stream.write("\r" + line + ("\n" if final else "\x1b[K"))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


# Dask settings of the embedded cluster (the workers get them from their nanny). One job per
# worker at a time (not Dask's default 1.1): then the jobs a worker holds are those it runs, and
# the progress line's "running" says so. The rest stops periodic work that long single-threaded
# jobs do not need and that costs CPU beside them: work stealing (every 100 ms; with one job per
# worker there is nothing to steal), the statistical profiler (every 10 ms), the event-loop
# watchdog (20 ms), the memory and system monitors (docs/sweeps.md, "Overhead and speed-up").
QUIET = {
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.scheduler.work-stealing": False,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "2s",
}


def connect(workers: Optional[int], scheduler: Optional[str]):
    """A Dask client: of the cluster at `scheduler`, or of a new LocalCluster with `workers`
    worker processes (default: one per core) of one thread each."""
    import logging

    import dask
    from distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler, timeout="30s"), None
    n = workers or os.cpu_count() or 1
    with dask.config.set(QUIET):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=logging.ERROR)
    return Client(cluster), cluster


_BUILD: Dict[str, Any] = {}


def worker_version() -> Dict[str, Any]:
    """What a worker runs: the package's version and the paper scenario's text hash (computed
    once a process)."""
    if not _BUILD:
        import hashlib
        _BUILD.update(version=unstuck.__version__, scenario=hashlib.sha256(
            unstuck.Scenario.paper().to_toml().encode()).hexdigest())
    return dict(_BUILD)


def dask_environment(settings: Optional[Dict[str, Any]] = None) -> Dict[str, str]:
    """The environment variables that give a Dask process the sweep's settings (QUIET by
    default; Dask reads DASK_A__B_C as a.b-c): for a scheduler and workers started by hand or
    by a batch system."""
    settings = QUIET if settings is None else settings
    return {"DASK_" + key.upper().replace(".", "__").replace("-", "_"): str(value)
            for key, value in settings.items()}


def check_workers(client) -> Optional[str]:
    """None if every worker runs the same unstuck as this process, else what differs."""
    mine = worker_version()
    try:
        theirs = client.run(worker_version)
    except Exception as e:  # noqa: BLE001 (e.g. unstuck missing on a worker)
        return f"the workers cannot run unstuck ({type(e).__name__}: {e})"
    for address, v in theirs.items():
        if v != mine:
            return (f"worker {address} runs unstuck {v['version']} (paper scenario "
                    f"{v['scenario'][:12]}), this process {mine['version']} "
                    f"({mine['scenario'][:12]}): install the same build on every worker")
    return None


def run_jobs(out: str, spec: Spec, jobs: List[Dict[str, Any]], client, progress: Progress,
             log, done: Optional[set] = None) -> Dict[str, Any]:
    """Submits the jobs without a shard and writes each one's shard as it finishes. Returns
    {"failed": [(job, error)], "seconds": total job seconds}. KeyboardInterrupt propagates
    (the shards written stay). done: the ids of the jobs already finished (finished_jobs();
    default: those with a shard)."""
    from distributed import as_completed
    unique = list({j["id"]: j for j in jobs}.values())
    if done is None:
        done = {j["id"] for j in unique if os.path.exists(shard_path(out, j))}
    todo = [j for j in unique if j["id"] not in done]
    done = len(unique) - len(todo)
    by_key = {}
    futures = []
    build = worker_version()
    for j in todo:
        # retries: a job whose worker died is rescheduled by the scheduler anyway; these cover
        # errors raised in the job (a worker's lost connection, say).
        f = client.submit(run_job, {**{k: v for k, v in j.items() if k != "values"},
                                    "build": build},
                          key="unstuck-sweep-" + j["id"], retries=2, pure=False)
        by_key[f.key] = j
        futures.append(f)
    failed, seconds = [], 0.0
    workers_seen = [0]

    def running():  # a scheduler round trip: only when the line is written
        r, w = _running(client)
        workers_seen[0] = max(workers_seen[0], w)
        return r, w

    # The line is written while no job finishes too (no workers yet, long jobs), every 10 s
    # (on a terminal, every second).
    ticking = threading.Event()

    def tick():
        while not ticking.wait(1.0 if progress.tty else 10.0):
            progress.show(done, running, len(failed))

    ticker = threading.Thread(target=tick, daemon=True)
    ticker.start()
    progress.show(done, running, 0, final=False)
    try:
        # with_results: the client's event loop fetches each result as its job finishes (a
        # result that lived on a worker which died since is recomputed elsewhere and waited
        # for), so this thread only writes shards.
        for f, result in as_completed(futures, with_results=True, raise_errors=False):
            j = by_key[f.key]
            if f.status != "finished":
                e = f.exception() if f.status == "error" else None
                what = f"{type(e).__name__}: {e}" if e is not None else f"job {f.status}"
                failed.append((j, what))
                log(f"job {j['id']} (variant {j['variant']}, seed {j['seed']}) failed: {what}")
            else:
                write_shard(out, spec, j, result["rows"])
                seconds += result["seconds"]
                done += 1
            f.release()
            progress.show(done, running, len(failed))
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        ticking.set()
        ticker.join()
    running()  # the workers there at the end count too
    progress.show(done, 0, len(failed), final=True)
    return {"failed": failed, "seconds": seconds, "workers": workers_seen[0]}


def _running(client) -> tuple:
    """(jobs running, workers) from the scheduler."""
    try:
        processing = client.processing()
        return sum(len(v) for v in processing.values()), len(processing)
    except Exception:  # noqa: BLE001 (the counts are only for the progress line)
        return 0, -1
