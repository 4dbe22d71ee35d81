"""The paper's experiment from Python: ``unstuck.run`` (one trial), ``unstuck.reproduce``, what
``unstuck reproduce`` writes to results.json (the C++ code that writes that file makes the dict),
and its runs as a pandas DataFrame; ``unstuck.benchmark`` and ``unstuck.evaluate``, what
``unstuck benchmark`` writes to benchmark.json and ``unstuck evaluate`` to detectors.json, made by
the same C++ code."""

from __future__ import annotations

import json
import os
import shlex
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _args
from ._unstuck import (Scenario, _benchmark_json, _conditions_json, _evaluate_json, _limits,
                       _reproduce_json)
from ._unstuck import run as _run

# What the compiled functions expect (their messages for values in their C types' range).
_TRIALS = f"a value in [1, {_limits['trials']}]"
_MAX_STEPS = "a value in [1, 10^12]"


class Results(dict):
    """The results.json document of one experiment, as a dict (seed, trials, max_steps,
    total_steps, wall_seconds, steps_per_second, threads, command, scenario_hash, starts,
    seed_derivation, conditions, comparisons); ``runs`` gives every trial as a DataFrame."""

    def __init__(self, document: Dict[str, Any]):
        """A results.json document (the dict ``json.load`` makes of the file)."""
        super().__init__(document)

    @property
    def runs(self):
        """One row per trial, in fixed dtypes whatever the values: condition (str), trial
        (int64), seed and start_seed (uint64: every seed exactly, so that ``pd.concat`` of
        two results, a Parquet file and a replay by ``unstuck.run(seed=...)`` keep it),
        found_all (bool), steps and patches_eaten (int64), failure (str, None when it found all
        food). Needs pandas (the ``pandas`` extra; ``sweep`` and ``test`` have it too)."""
        try:
            import pandas
        except ModuleNotFoundError as e:
            raise ModuleNotFoundError(
                "Results.runs needs pandas: pip install pandas, or the package with its pandas "
                "extra (pip install \"unstuck[pandas]\"; the sweep extra has it too)"
            ) from e
        rows = [(c["name"], r) for c in self["conditions"] for r in c["runs"]]
        columns = {
            "condition": [c for c, _ in rows],
            "trial": np.array([r["trial"] for _, r in rows], dtype=np.int64),
            "seed": np.array([r["seed"] for _, r in rows], dtype=np.uint64),
            "start_seed": np.array([r["start_seed"] for _, r in rows], dtype=np.uint64),
            "found_all": np.array([r["found_all"] for _, r in rows], dtype=bool),
            "steps": np.array([r["steps"] for _, r in rows], dtype=np.int64),
            "patches_eaten": np.array([r["patches_eaten"] for _, r in rows], dtype=np.int64),
            "failure": [r.get("failure") for _, r in rows],
        }
        return pandas.DataFrame(columns, columns=["condition", *_RUN_KEYS])


#: The dtypes of `Results.runs`'s number columns, fixed whatever the values (condition and
#: failure are pandas' text columns: object in pandas 2, str in pandas 3).
RUN_DTYPES = {"trial": "int64", "seed": "uint64", "start_seed": "uint64", "found_all": "bool",
              "steps": "int64", "patches_eaten": "int64"}


class RunResult(NamedTuple):
    """What `run` returns: the trial's trace and its summary."""

    #: One numpy array per column of ``unstuck run --trace``, one entry per step from step 0
    #: (None with ``trace=False``).
    trace: Optional[Dict[str, np.ndarray]]
    #: The run as results.json holds it (trial, seed, start_seed, found_all, steps,
    #: patches_eaten, failure, fault_step after a numerical fault), with condition, start and
    #: end (x, y, heading).
    summary: Dict[str, Any]


def run(condition: str, *, seed: int = 1, trial: int = 0, scenario: Optional[Scenario] = None,
        max_steps: int = 1_000_000, starts: str = "independent", trace: bool = True
        ) -> RunResult:
    """One trial of the foraging task: exactly trial ``trial`` of ``unstuck reproduce --seed
    SEED`` for that condition, and ``unstuck run`` with the same arguments.

    Args:
        condition: a name of the condition table (``unstuck.conditions()``).
        seed: the experiment's seed, an int in [0, 2**64).
        trial: the trial's index (>= 0).
        scenario: an `unstuck.Scenario` (default None: the paper's).
        max_steps: the step limit (>= 1).
        starts: ``"independent"`` or ``"shared"`` (docs/model.md, "Random streams").
        trace: False to skip the trace (faster; ``trace`` is then None).

    Returns:
        A `RunResult` (trace, summary): ``trace`` a dict of numpy arrays with the columns of
        ``unstuck run --trace`` (step, x, y, heading, stasis, cyclic, gate, patches_left, taste,
        lsi, rsi, ts, lm, rm, chem_left, chem_right), ``summary`` a dict with the keys of a run
        in results.json and condition, start and end.

    Runs without the GIL; Ctrl-C stops it (KeyboardInterrupt). A bad argument raises TypeError
    or ValueError naming it.
    """
    t, summary = _run(
        _args.string(condition, "condition"),
        seed=_args.seed(seed),
        trial=_args.integer(trial, "trial", _args.INT, "a value >= 0"),
        scenario=_args.scenario(scenario),
        max_steps=_args.integer(max_steps, "max_steps", _args.LLONG, _MAX_STEPS),
        starts=_args.string(starts, "starts"),
        trace=_args.boolean(trace, "trace"),
    )
    return RunResult(t, summary)


_RUN_KEYS = ["trial", "seed", "start_seed", "found_all", "steps", "patches_eaten", "failure"]


def conditions() -> list:
    """The condition table, as ``unstuck conditions --json`` prints it: one dict per condition
    (name, label, colour, dashed, paper, gate_fixed, gate_stasis, gate_cyclic, inject,
    motor_noise, strategy, stream, timeline, deterministic); ``paper`` is the paper's row
    (found_all, mean_steps, sd_steps, trials, note) or None."""
    return json.loads(_conditions_json())["conditions"]


def command_line(*, conditions: Optional[Sequence[str]] = None, seed: int = 1, trials: int = 100,
                 max_steps: int = 1_000_000, scenario: Optional[Scenario] = None,
                 starts: str = "independent") -> str:
    """The ``unstuck reproduce`` command that runs the same trials as `reproduce` with these
    arguments (bad ones raise TypeError or ValueError naming them)."""
    conditions = _args.names(conditions, "conditions")
    seed = _args.seed(seed)
    trials = _args.integer(trials, "trials", _args.INT, _TRIALS)
    max_steps = _args.integer(max_steps, "max_steps", _args.LLONG, _MAX_STEPS)
    scenario = _args.scenario(scenario)
    starts = _args.string(starts, "starts")
    words = ["unstuck", "reproduce", "--seed", str(seed), "--trials", str(trials),
             "--max-steps", str(max_steps)]
    if conditions is not None:
        words += ["--conditions", ",".join(conditions)]
    if starts != "independent":
        words += ["--starts", starts]
    if scenario is not None:
        if scenario.source is not None:
            words += ["--scenario", scenario.source]
        for s in scenario.settings:
            words += ["--set", s]
    return shlex.join(words)


def reproduce(*, conditions: Optional[Sequence[str]] = None, seed: int = 1, trials: int = 100,
              max_steps: int = 1_000_000, scenario: Optional[Scenario] = None, lanes: int = 0,
              threads: int = 0, starts: str = "independent") -> Results:
    """The paper's experiment, as ``unstuck reproduce`` runs it.

    Args:
        conditions: the names of the conditions to run (a list; default None: the paper's,
            every condition with a paper row).
        seed: the experiment's seed, an int in [0, 2**64).
        trials: trials per condition (>= 1).
        max_steps: each trial's step limit (>= 1).
        scenario: an `unstuck.Scenario` (default None: the paper's).
        lanes: 0 (the widest SIMD batch), 8, 4 or 1; the same trials at any width.
        threads: 0 (every hardware thread) or a count; the same trials at any count.
        starts: ``"independent"`` or ``"shared"``.

    Returns:
        What results.json holds for them: a `Results` (a dict; its ``command`` is the
        equivalent ``unstuck reproduce`` command line, its ``runs`` a DataFrame).

    Runs without the GIL; Ctrl-C raises KeyboardInterrupt. A bad argument raises TypeError or
    ValueError naming it (an unknown condition, a bad value).
    """
    conditions = _args.names(conditions, "conditions")
    lanes = _args.integer(lanes, "lanes", _args.INT, "0, 1, 4 or 8")
    threads = _args.integer(threads, "threads", _args.INT,
                            f"0 (all cores) or a count up to {_limits['threads']}")
    command = command_line(conditions=conditions, seed=seed, trials=trials, max_steps=max_steps,
                           scenario=scenario, starts=starts)
    text = _reproduce_json(conditions=conditions, seed=seed, trials=trials, max_steps=max_steps,
                           scenario=scenario, lanes=lanes, threads=threads, starts=starts,
                           command=command)
    return Results(json.loads(text))


def _whole(name: str, value: Any, low: int, high: Optional[int] = None) -> int:
    """``value`` as an int from ``low`` (to ``high``, the limits every front end shares):
    TypeError naming ``name`` if it is not an int (a bool is not one), ValueError if it is out
    of range."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name}: expected an int, got {type(value).__name__}")
    if high is not None and not low <= value <= high:
        raise ValueError(f"{name}: expected a value in [{low}, {high}], got {value}")
    if value < low:
        raise ValueError(f"{name}: expected at least {low}, got {value}")
    return value


def _seed(value: Any) -> int:
    _whole("seed", value, 0)
    if value >= 2**64:
        raise ValueError(f"seed: expected at most 2**64 - 1, got {value}")
    return value


def _names(name: str, value: Any) -> Optional[List[str]]:
    """A list of names (None stays None): TypeError naming ``name`` for a str or a non-str item."""
    if value is None:
        return None
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise TypeError(f"{name}: expected a list of names, got {type(value).__name__}")
    for item in value:
        if not isinstance(item, str):
            raise TypeError(f"{name}: expected names (str), got {type(item).__name__}")
    return list(value)


def benchmark(*, families: Optional[Sequence[str]] = None, arenas: int = 20, trials: int = 100,
              max_steps: int = 1_000_000, seed: int = 1,
              conditions: Optional[Sequence[str]] = None, settings: Sequence[str] = (),
              settings_file: Optional[Union[str, "os.PathLike[str]"]] = None,
              starts: str = "shared", lanes: int = 0, threads: int = 0) -> Dict[str, Any]:
    """Every condition (or those named) on arenas drawn from families, as ``unstuck benchmark``
    runs it (docs/benchmark.md): ``arenas`` arenas of each family (default: all five; the paper
    family has one), ``trials`` trials per arena and condition, on the paper scenario with
    ``settings`` applied first (KEY=VALUE texts, as ``--set``; CONDITION:KEY=VALUE on that
    condition's trials alone, on each arena's file), each condition with its own settings from
    ``settings_file`` (a tuned-settings file, as ``--settings``; ``python -m unstuck.tune``
    writes one) before those; ``starts`` "shared" (paired trials, the default) or
    "independent", as ``--starts``. Returns what benchmark.json holds
    (a dict; its ``command`` is the equivalent command line), without writing any file; the
    same whatever ``threads`` (0: every hardware thread) and ``lanes``. Runs without the GIL;
    Ctrl-C raises KeyboardInterrupt. A wrong type raises TypeError naming the argument, a bad
    name or value ValueError."""
    families = _names("families", families)
    conditions = _names("conditions", conditions)
    settings = _names("settings", settings) or []
    _whole("arenas", arenas, 1)
    _whole("trials", trials, 1, _limits["trials"])
    _whole("max_steps", max_steps, 1, _limits["max_steps"])
    _seed(seed)
    _whole("lanes", lanes, 0)
    _whole("threads", threads, 0, _limits["threads"])
    if not isinstance(starts, str):
        raise TypeError(f"starts: expected 'shared' or 'independent', got {type(starts).__name__}")
    if starts not in ("shared", "independent"):
        raise ValueError(f"starts: expected 'shared' or 'independent', got {starts!r}")
    if settings_file is not None:
        if not isinstance(settings_file, (str, os.PathLike)):
            raise TypeError("settings_file: expected a path, got "
                            f"{type(settings_file).__name__}")
        settings_file = os.fspath(settings_file)
        if not isinstance(settings_file, str):
            raise TypeError("settings_file: expected a path as text, got bytes")
    if families is None:
        families = ["paper", "box-canyon", "maze", "clutter", "rooms"]
    words = ["unstuck", "benchmark", "--families", ",".join(families), "--arenas", str(arenas),
             "--trials", str(trials), "--max-steps", str(max_steps), "--seed", str(seed)]
    if conditions is not None:
        words += ["--conditions", ",".join(conditions)]
    for s in settings:
        words += ["--set", s]
    if settings_file is not None:
        words += ["--settings", settings_file]
    if starts != "shared":
        words += ["--starts", starts]
    text = _benchmark_json(families=families, arenas=arenas, trials=trials, max_steps=max_steps,
                           seed=seed, conditions=conditions, settings=settings,
                           settings_file=settings_file or "", starts=starts, lanes=lanes,
                           threads=threads, command=shlex.join(words))
    return json.loads(text)


def evaluate(*, conditions: Optional[Sequence[str]] = None, trials: int = 8, seed: int = 1,
             max_steps: int = 50_000, families: Optional[Sequence[str]] = None, arenas: int = 10,
             horizons: Sequence[float] = (60.0, 300.0, 1000.0), bootstrap: int = 1000,
             scenario: Optional[Scenario] = None, threads: int = 0) -> Dict[str, Any]:
    """Every stuck and loop detector scored on the traces of agents that do not escape, as
    ``unstuck evaluate`` scores them (docs/detectors.md): ``trials`` traces of each agent
    (default: reactive and reactive+noise, which act on no alarm) on each arena (``arenas`` of
    each generated family of ``families``, default all five; the paper family is ``scenario``'s
    own arena, default the paper's, and the base the others are drawn from), at most
    ``max_steps`` steps each; each step labelled productive if the agent eats within a horizon
    H (each of ``horizons``, in seconds) after it, with ``bootstrap`` resamples of the traces for
    the intervals. Returns what detectors.json holds (a dict; its ``command`` is the equivalent
    command line), without writing any file; the same whatever ``threads``. Runs without the
    GIL. A wrong type raises TypeError naming the argument, a bad name or value ValueError."""
    conditions = _names("conditions", conditions)
    families = _names("families", families)
    _whole("trials", trials, 1, _limits["trials"])
    _seed(seed)
    _whole("max_steps", max_steps, 1, _limits["max_steps"])
    _whole("arenas", arenas, 1)
    _whole("bootstrap", bootstrap, 0)
    _whole("threads", threads, 0, _limits["threads"])
    if isinstance(horizons, (str, bytes)) or not isinstance(horizons, Sequence):
        raise TypeError(f"horizons: expected a list of seconds, got {type(horizons).__name__}")
    for h in horizons:
        if isinstance(h, bool) or not isinstance(h, (int, float)):
            raise TypeError(f"horizons: expected numbers (seconds), got {type(h).__name__}")
    horizons = [float(h) for h in horizons]
    if scenario is not None and not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected an unstuck.Scenario, got {type(scenario).__name__}")
    if families is None:
        families = ["paper", "box-canyon", "maze", "clutter", "rooms"]
    words = ["unstuck", "evaluate", "--trials", str(trials), "--seed", str(seed), "--max-steps",
             str(max_steps), "--families", ",".join(families), "--arenas", str(arenas),
             "--horizons", ",".join(repr(h) for h in horizons), "--bootstrap", str(bootstrap)]
    if conditions is not None:
        words += ["--conditions", ",".join(conditions)]
    if scenario is not None:
        if scenario.source is not None:
            words += ["--scenario", scenario.source]
        for s in scenario.settings:
            words += ["--set", s]
    text = _evaluate_json(conditions=conditions, trials=trials, seed=seed, max_steps=max_steps,
                          families=families, arenas=arenas, horizons=horizons,
                          bootstrap=bootstrap, scenario=scenario, threads=threads,
                          command=shlex.join(words))
    return json.loads(text)


__all__ = ["RUN_DTYPES", "Results", "RunResult", "benchmark", "command_line", "conditions",
           "evaluate", "reproduce", "run"]
