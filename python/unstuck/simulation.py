"""The paper's experiment from Python: ``unstuck.reproduce``, what ``unstuck reproduce`` writes to
results.json (the C++ code that writes that file makes the dict), and its runs as a pandas
DataFrame; ``unstuck.benchmark`` and ``unstuck.evaluate``, what ``unstuck benchmark`` writes to
benchmark.json and ``unstuck evaluate`` to detectors.json, made by the same C++ code."""

from __future__ import annotations

import json
import shlex
from typing import Any, Dict, List, Optional, Sequence

from ._unstuck import (Scenario, _benchmark_json, _conditions_json, _evaluate_json, _limits,
                       _reproduce_json)


class Results(dict):
    """The results.json document of one experiment, as a dict (seed, trials, max_steps,
    total_steps, wall_seconds, steps_per_second, threads, command, scenario_hash, starts,
    seed_derivation, conditions, comparisons); ``runs`` gives every trial as a DataFrame."""

    @property
    def runs(self):
        """One row per trial: condition, trial, seed, start_seed, found_all, steps,
        patches_eaten, failure (None when it found all food). Needs pandas."""
        try:
            import pandas
        except ModuleNotFoundError as e:
            raise ModuleNotFoundError(
                "Results.runs needs pandas (pip install pandas, or the package's sweep extra)"
            ) from e
        rows = [{"condition": c["name"], **{k: r.get(k) for k in _RUN_KEYS}}
                for c in self["conditions"] for r in c["runs"]]
        return pandas.DataFrame(rows, columns=["condition", *_RUN_KEYS])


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
    """The ``unstuck reproduce`` command that runs the same trials."""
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
    """The paper's experiment, as ``unstuck reproduce`` runs it: every condition (or those named
    in ``conditions``) for ``trials`` trials on ``scenario`` (default: the paper's), the same
    trials whatever ``threads`` (0: every hardware thread) and ``lanes`` (0: the widest SIMD
    batch; 8, 4 or 1). Returns what results.json holds for them (a ``Results``, a dict; its
    ``command`` is the equivalent ``unstuck reproduce`` command line). Runs without the GIL;
    Ctrl-C raises KeyboardInterrupt. Bad names and values raise ValueError naming them."""
    if conditions is not None:
        if isinstance(conditions, str):
            raise TypeError("conditions: expected a list of condition names, got a str")
        conditions = list(conditions)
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
              lanes: int = 0, threads: int = 0) -> Dict[str, Any]:
    """Every condition (or those named) on arenas drawn from families, as ``unstuck benchmark``
    runs it (docs/benchmark.md): ``arenas`` arenas of each family (default: all five; the paper
    family has one), ``trials`` trials per arena and condition, on the paper scenario with
    ``settings`` applied first (KEY=VALUE texts, as ``--set``). Returns what benchmark.json holds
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
    if families is None:
        families = ["paper", "box-canyon", "maze", "clutter", "rooms"]
    words = ["unstuck", "benchmark", "--families", ",".join(families), "--arenas", str(arenas),
             "--trials", str(trials), "--max-steps", str(max_steps), "--seed", str(seed)]
    if conditions is not None:
        words += ["--conditions", ",".join(conditions)]
    for s in settings:
        words += ["--set", s]
    text = _benchmark_json(families=families, arenas=arenas, trials=trials, max_steps=max_steps,
                           seed=seed, conditions=conditions, settings=settings, lanes=lanes,
                           threads=threads, command=shlex.join(words))
    return json.loads(text)


def evaluate(*, conditions: Optional[Sequence[str]] = None, trials: int = 10, seed: int = 1,
             max_steps: int = 20_000, window: int = 1000, scenario: Optional[Scenario] = None,
             threads: int = 0) -> Dict[str, Any]:
    """Every stuck and loop detector scored on labelled forager traces, as ``unstuck evaluate``
    scores them (docs/detectors.md): ``trials`` traces of each condition (default: the paper's)
    of at most ``max_steps`` steps, labelled with windows of ``window`` steps, on ``scenario``
    (default: the paper's). Returns what detectors.json holds (a dict; its ``command`` is the
    equivalent command line), without writing any file; the same whatever ``threads``. Runs
    without the GIL. A wrong type raises TypeError naming the argument, a bad name or value
    ValueError."""
    conditions = _names("conditions", conditions)
    _whole("trials", trials, 1, _limits["trials"])
    _seed(seed)
    _whole("max_steps", max_steps, 1, _limits["max_steps"])
    _whole("window", window, 2)
    _whole("threads", threads, 0, _limits["threads"])
    if scenario is not None and not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected an unstuck.Scenario, got {type(scenario).__name__}")
    words = ["unstuck", "evaluate", "--trials", str(trials), "--seed", str(seed), "--max-steps",
             str(max_steps), "--window", str(window)]
    if conditions is not None:
        words += ["--conditions", ",".join(conditions)]
    if scenario is not None:
        if scenario.source is not None:
            words += ["--scenario", scenario.source]
        for s in scenario.settings:
            words += ["--set", s]
    text = _evaluate_json(conditions=conditions, trials=trials, seed=seed, max_steps=max_steps,
                          window=window, scenario=scenario, threads=threads,
                          command=shlex.join(words))
    return json.loads(text)


__all__ = ["Results", "benchmark", "command_line", "conditions", "evaluate", "reproduce"]
