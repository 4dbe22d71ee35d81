"""The paper's experiment from Python: ``unstuck.reproduce``, what ``unstuck reproduce`` writes to
results.json (the C++ code that writes that file makes the dict), and its runs as a pandas
DataFrame."""

from __future__ import annotations

import json
import shlex
from typing import Optional, Sequence

from ._unstuck import Scenario, _conditions_json, _reproduce_json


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


__all__ = ["Results", "command_line", "conditions", "reproduce"]
