"""Equal tuning: every condition's constants searched on the same budget, on training arenas.

``python -m unstuck.tune --out tuned.json`` (docs/tuning.md). Every condition of the benchmark
with constants to tune (all but reactive, which has none), the paper's included, gets the same
search: the same number of candidate settings (candidate 0 its defaults, candidates 1 .. N-1 one
seeded Latin hypercube design in the unit cube, the same points for every condition, mapped into
each condition's documented ranges, ``SPACE``), each run on the same training arenas (benchmark
seed ``--seed``, families without the paper arena, arena seeds checked disjoint from the
held-out benchmark's), with the same trials and step limit. Each candidate is one
``unstuck.benchmark`` of every condition at its candidate-i constants (``CONDITION:KEY=VALUE``
settings), so trial k of every condition in an arena starts from the same pose.

A condition's chosen setting is its best candidate by the objective: the most trials that found
all food over the training arenas, then the lowest median over arenas of the rows' Kaplan-Meier
median steps (an arena whose curve never reaches one half counts as longer than any), then the
lowest candidate index (the defaults first). The output is a tuned-settings file that
``unstuck benchmark --settings FILE`` (and ``unstuck.benchmark(settings_file=...)``) takes, with
its provenance: the command, the budget, the design, the seeds, the objective and every
candidate's scores.

The search is deterministic for its seeds: the results do not depend on ``--workers`` (the
benchmark's threads), and an interrupted tuning (Ctrl-C) keeps its finished candidates in
OUT.journal.jsonl, which the same command then reuses.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import os
import shlex
import sys
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np

from ._files import write_text_atomically

__all__ = ["Param", "SPACE", "DEFAULT_FAMILIES", "latin_hypercube", "candidates", "score",
           "choose", "search", "run", "main"]


@dataclasses.dataclass(frozen=True)
class Param:
    """One constant searched: a scenario key and its range; ``log`` spaces it geometrically."""

    key: str
    low: float
    high: float
    log: bool = False

    def value(self, u: float) -> float:
        """The constant at unit coordinate u in [0, 1), rounded to 4 significant digits."""
        if self.log:
            x = math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        else:
            x = self.low + u * (self.high - self.low)
        return float(f"{x:.4g}")


_TAU_S = Param("detectors.stasis.tau_s", 0.0015, 0.006, log=True)    # default 0.003
_W_MAX = Param("detectors.gate.w_max", 4.0, 12.0)                      # default 8
_TAU_SIGMA = Param("detectors.gate.tau_sigma", 0.2, 0.6)               # default 0.4

# The search space of every tunable condition: its own constants, ranges about half to twice
# the defaults (docs/tuning.md has the table and the defaults).
SPACE: Dict[str, List[Param]] = {
    "random": [Param("conditions.random_weight", 3.0, 15.0)],
    "stasis": [_TAU_S, _W_MAX, _TAU_SIGMA],
    "stasis+noise": [_TAU_S, _W_MAX, _TAU_SIGMA,
                     Param("conditions.noise_amplitude", 0.025, 0.1, log=True)],
    "stasis+cyclic": [_TAU_S, _W_MAX, _TAU_SIGMA,
                      Param("detectors.cycle.window", 0.5, 2.0, log=True)],
    "stasis+recurrence": [_TAU_S, _W_MAX, _TAU_SIGMA,
                          Param("detectors.recurrence.tolerance", 2.5e-4, 1e-3, log=True)],
    "progress+recovery": [Param("strategies.progress-recovery.radius", 2.5, 10.0, log=True),
                          Param("strategies.progress-recovery.time", 3.0, 20.0, log=True)],
    "progress+random-turn": [Param("strategies.progress-random-turn.radius", 2.5, 10.0, log=True),
                             Param("strategies.progress-random-turn.time", 3.0, 20.0, log=True)],
    "reward-timeout": [Param("strategies.reward-timeout.time", 5.0, 40.0, log=True),
                       Param("strategies.reward-timeout.duration", 3.0, 20.0, log=True),
                       Param("strategies.reward-timeout.weight", 4.0, 12.0)],
    "levy": [Param("strategies.levy.time", 2.0, 20.0, log=True),
             Param("strategies.levy.mu", 1.5, 3.0),
             Param("strategies.levy.min_length", 1.0, 8.0, log=True)],
    "avoid-past": [Param("strategies.avoid-past.cell", 3.0, 10.0, log=True),
                   Param("strategies.avoid-past.gain", 0.02, 0.5, log=True),
                   Param("strategies.avoid-past.max_current", 0.1, 0.5)],
}

DEFAULT_FAMILIES = ["box-canyon", "maze", "clutter", "rooms"]

OBJECTIVE = ("the most trials that found all food over the training arenas; ties: the lowest "
             "median over arenas of the rows' Kaplan-Meier median steps (an arena whose curve "
             "never reaches one half counts as longer than any); ties: the lowest candidate "
             "index (0: the defaults)")


def latin_hypercube(n: int, dims: int, seed: int) -> np.ndarray:
    """n points in [0, 1)^dims, one in each of the n strata of every coordinate (a Latin
    hypercube), from numpy's PCG64 seeded with ``seed``: the same seed gives the same points."""
    rng = np.random.Generator(np.random.PCG64(seed))
    points = np.empty((n, dims))
    for d in range(dims):
        points[:, d] = (rng.permutation(n) + rng.random(n)) / n
    return points


def candidates(space: Mapping[str, Sequence[Param]], budget: int,
               seed: int) -> Dict[str, List[Dict[str, float]]]:
    """Per condition, ``budget`` settings {key: value}: the defaults ({}) first, then the
    design's budget - 1 points, the same unit points for every condition (a condition of d
    constants takes the first d coordinates), mapped into its ranges."""
    if budget < 1:
        raise ValueError(f"budget: expected at least 1 candidate, got {budget}")
    dims = max((len(p) for p in space.values()), default=0)
    points = latin_hypercube(budget - 1, dims, seed) if budget > 1 else np.empty((0, dims))
    out: Dict[str, List[Dict[str, float]]] = {}
    for name, params in space.items():
        out[name] = [{}] + [{p.key: p.value(float(u[i])) for i, p in enumerate(params)}
                            for u in points]
    return out


def score(rows: Sequence[Mapping[str, Any]], condition: str) -> Dict[str, Any]:
    """A condition's score over its benchmark rows: trials, trials that found all food, their
    rate, and the median over arenas of the rows' Kaplan-Meier medians (None: the median arena's
    curve never reaches one half)."""
    mine = [r for r in rows if r["condition"] == condition]
    trials = sum(r["trials"] for r in mine)
    found = sum(r["found_all"] for r in mine)
    medians = sorted(math.inf if r["median_steps"] is None else r["median_steps"] for r in mine)
    if medians:
        n = len(medians)
        mid = medians[n // 2] if n % 2 else (medians[n // 2 - 1] + medians[n // 2]) / 2
    else:
        mid = math.inf
    return {"trials": trials, "found_all": found, "rate": found / trials if trials else 0.0,
            "median_steps": None if math.isinf(mid) else mid}


def _key(i: int, s: Mapping[str, Any]):
    m = s["median_steps"]
    return (-s["found_all"], math.inf if m is None else m, i)


def choose(scores: Sequence[Mapping[str, Any]]) -> int:
    """The index of the best of one condition's candidates' scores (OBJECTIVE)."""
    if not scores:
        raise ValueError("scores: expected at least one candidate's score")
    return min(range(len(scores)), key=lambda i: _key(i, scores[i]))


Evaluate = Callable[[int, Dict[str, Dict[str, float]]], Dict[str, Dict[str, Any]]]


def search(space: Mapping[str, Sequence[Param]], budget: int, seed: int,
           evaluate: Evaluate) -> Dict[str, Any]:
    """The search itself: candidate i of every condition at once is scored by
    ``evaluate(i, {condition: settings})`` -> {condition: score}; returns the candidates, every
    score and each condition's chosen index."""
    cands = candidates(space, budget, seed)
    scores: Dict[str, List[Dict[str, Any]]] = {c: [] for c in space}
    for i in range(budget):
        got = evaluate(i, {c: cands[c][i] for c in space})
        for c in space:
            scores[c].append(got[c])
    chosen = {c: choose(scores[c]) for c in space}
    return {"candidates": cands, "scores": scores, "chosen": chosen}


def _arena_seeds(doc: Mapping[str, Any]) -> Dict[str, List[int]]:
    out: Dict[str, List[int]] = {}
    for a in doc["arenas"]:
        out.setdefault(a["family"], []).append(a["arena_seed"])
    return out


def _settings_words(settings: Mapping[str, Mapping[str, float]]) -> List[str]:
    return [f"{c}:{k}={v!r}" for c, s in settings.items() for k, v in s.items()]


class _Journal:
    """OUT.journal.jsonl: a header with the tuning's settings, then one line per finished
    candidate; a tuning with other settings refuses it."""

    def __init__(self, path: str, header: Dict[str, Any]):
        self.path = path
        self.done: Dict[int, Dict[str, Any]] = {}
        if os.path.exists(path):
            with open(path, encoding="utf-8") as f:
                lines = [json.loads(line) for line in f if line.strip()]
            if not lines or lines[0] != header:
                raise ValueError(f"{path}: the journal of a tuning with other settings; run the "
                                 "same command again to finish it, or delete the file")
            for line in lines[1:]:
                self.done[line["candidate"]] = line["scores"]
            self.file = open(path, "a", encoding="utf-8")
        else:
            self.file = open(path, "w", encoding="utf-8")
            self._write(header)

    def _write(self, doc: Dict[str, Any]) -> None:
        self.file.write(json.dumps(doc) + "\n")
        self.file.flush()
        os.fsync(self.file.fileno())

    def add(self, i: int, scores: Dict[str, Any]) -> None:
        self._write({"candidate": i, "scores": scores})

    def close(self) -> None:
        self.file.close()


def _check_out(out: str) -> None:
    # A file there is replaced only if it is a tuned-settings file (this command's own output).
    if not os.path.exists(out):
        return
    try:
        with open(out, encoding="utf-8") as f:
            if json.load(f).get("unstuck_settings") == 1:
                return
    except (OSError, ValueError, AttributeError):
        pass
    raise ValueError(f"--out {out}: the file exists and is not a tuned-settings file; "
                     "expected a new path (it is not replaced)")


def run(*, out: str, budget: int = 16, design_seed: int = 1,
        families: Sequence[str] = tuple(DEFAULT_FAMILIES), arenas: int = 3, trials: int = 10,
        max_steps: int = 200_000, seed: int = 1001, held_out_seed: int = 1,
        held_out_arenas: int = 20, conditions: Optional[Sequence[str]] = None,
        workers: int = 0, command: str = "", log: Callable[[str], None] = lambda s: None
        ) -> Dict[str, Any]:
    """Tunes every condition of ``conditions`` (default: all of SPACE) on the same budget and
    writes the tuned-settings file ``out`` (atomically; returns its document). Raises
    ValueError for a bad argument (naming it), TypeError for a wrong type."""
    import unstuck

    for name, value, low in (("budget", budget, 1), ("arenas", arenas, 1), ("trials", trials, 1),
                             ("max_steps", max_steps, 1), ("seed", seed, 0),
                             ("design_seed", design_seed, 0), ("held_out_seed", held_out_seed, 0),
                             ("held_out_arenas", held_out_arenas, 1), ("workers", workers, 0)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"{name}: expected an int, got {type(value).__name__}")
        if value < low:
            raise ValueError(f"{name}: expected at least {low}, got {value}")
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out: expected a path, got {type(out).__name__}")
    out = os.fspath(out)
    families = list(families)
    if "paper" in families:
        raise ValueError("families: the paper family's one arena is a held-out arena; expected "
                         "generated families only")
    if conditions is None:
        conditions = list(SPACE)
    conditions = list(conditions)
    for c in conditions:
        if c not in SPACE:
            raise ValueError(f"conditions: no search space for '{c}' (expected some of "
                             f"{', '.join(SPACE)}; reactive has no constants to tune)")
    if len(set(conditions)) != len(conditions) or not conditions:
        raise ValueError("conditions: expected each condition once, at least one")
    _check_out(out)
    space = {c: SPACE[c] for c in conditions}

    # The arenas: training (benchmark seed `seed`) disjoint from the held-out benchmark's.
    probe = dict(arenas=arenas, trials=1, max_steps=1, conditions=["reactive"], threads=workers)
    train = _arena_seeds(unstuck.benchmark(families=families, seed=seed, **probe))
    held = _arena_seeds(unstuck.benchmark(families=families, seed=held_out_seed,
                                          **{**probe, "arenas": held_out_arenas}))
    for fam in families:
        common = set(train[fam]) & set(held[fam])
        if common:
            raise ValueError(f"seed: training arenas {sorted(common)} of {fam} are among the "
                             f"held-out benchmark's (seed {held_out_seed}); expected another seed")

    config = {"budget": budget, "design": "latin-hypercube", "design_seed": design_seed,
              "families": families, "arenas_per_family": arenas, "trials": trials,
              "max_steps": max_steps, "seed": seed, "starts": "shared",
              "conditions": conditions,
              "space": {c: [dataclasses.asdict(p) for p in ps] for c, ps in space.items()}}
    header = {"unstuck_tune_journal": 1, "version": unstuck.__version__, "config": config}
    journal = _Journal(out + ".journal.jsonl", header)

    def evaluate(i: int, settings: Dict[str, Dict[str, float]]) -> Dict[str, Dict[str, Any]]:
        if i in journal.done:
            log(f"candidate {i} of 0-{budget - 1}: from the journal")
            return journal.done[i]
        doc = unstuck.benchmark(families=families, arenas=arenas, trials=trials,
                                max_steps=max_steps, seed=seed, conditions=conditions,
                                settings=_settings_words(settings), threads=workers)
        got = {c: score(doc["rows"], c) for c in conditions}
        journal.add(i, got)
        which = " (the defaults)" if i == 0 else ""
        log(f"candidate {i} of 0-{budget - 1}{which}: " + ", ".join(
            f"{c} {got[c]['found_all']}/{got[c]['trials']}" for c in conditions))
        return got

    try:
        result = search(space, budget, design_seed, evaluate)
    finally:
        journal.close()
    chosen = result["chosen"]
    doc = {
        "unstuck_settings": 1,
        "conditions": {c: result["candidates"][c][chosen[c]] for c in conditions},
        "provenance": {
            "command": command,
            "unstuck_version": unstuck.__version__,
            "objective": OBJECTIVE,
            "budget": {"candidates_per_condition": budget,
                       "candidate_0": "the defaults",
                       "design": f"Latin hypercube of {budget - 1} points, numpy PCG64 seed "
                                 f"{design_seed}, the same unit points for every condition",
                       "trials_per_candidate": trials * sum(len(v) for v in train.values()),
                       "trials_per_condition": budget * trials *
                       sum(len(v) for v in train.values())},
            "training": {"benchmark_seed": seed, "families": families,
                         "arenas_per_family": arenas, "arena_seeds": train, "trials": trials,
                         "max_steps": max_steps, "starts": "shared"},
            "held_out": {"benchmark_seed": held_out_seed, "arenas_per_family": held_out_arenas,
                         "disjoint_from_training": True},
            "space": config["space"],
            "chosen": chosen,
            "candidates": {c: [{"settings": result["candidates"][c][i],
                                **result["scores"][c][i]} for i in range(budget)]
                           for c in conditions},
        },
    }
    write_text_atomically(out, json.dumps(doc, indent=1) + "\n")
    os.remove(journal.path)
    return doc


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m unstuck.tune", description=__doc__.split("\n\n")[0],
        epilog="docs/tuning.md describes the search, the ranges and the objective.")
    ap.add_argument("--out", default="tuned.json", help="the tuned-settings file (JSON)")
    ap.add_argument("--budget", type=int, default=16,
                    help="candidate settings per condition, the defaults included (16)")
    ap.add_argument("--design-seed", type=int, default=1, help="the design's seed (1)")
    ap.add_argument("--families", default=",".join(DEFAULT_FAMILIES),
                    help="training families, comma-separated (not paper)")
    ap.add_argument("--arenas", type=int, default=3, help="training arenas per family (3)")
    ap.add_argument("--trials", type=int, default=10, help="trials per arena and candidate (10)")
    ap.add_argument("--max-steps", type=int, default=200_000, help="step limit (200,000)")
    ap.add_argument("--seed", type=int, default=1001,
                    help="the training benchmark's seed: its arenas and trials (1001)")
    ap.add_argument("--held-out-seed", type=int, default=1,
                    help="the held-out benchmark's seed, whose arenas training must avoid (1)")
    ap.add_argument("--held-out-arenas", type=int, default=20,
                    help="the held-out benchmark's arenas per family (20)")
    ap.add_argument("--conditions", default=None,
                    help="comma-separated conditions to tune (default: all but reactive)")
    ap.add_argument("--workers", type=int, default=0,
                    help="threads of each candidate's benchmark (0: all cores); the results "
                         "are the same whatever it is")
    return ap


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = _parser()
    a = ap.parse_args(argv)
    words = ["python", "-m", "unstuck.tune"] + list(sys.argv[1:] if argv is None else argv)

    def log(line: str) -> None:
        print(line, flush=True)

    try:
        doc = run(out=a.out, budget=a.budget, design_seed=a.design_seed,
                  families=[f for f in a.families.split(",")], arenas=a.arenas,
                  trials=a.trials, max_steps=a.max_steps, seed=a.seed,
                  held_out_seed=a.held_out_seed, held_out_arenas=a.held_out_arenas,
                  conditions=None if a.conditions is None else a.conditions.split(","),
                  workers=a.workers, command=shlex.join(words), log=log)
    except (ValueError, TypeError) as e:
        # The package's own messages name the argument as a keyword; the flag is its
        # command-line spelling.
        text = str(e)
        name = text.split(":", 1)[0]
        if name.replace("_", "").isalpha() and not name.startswith("--") and "/" not in name:
            text = "--" + name.replace("_", "-") + text[len(name):]
        print(f"python -m unstuck.tune: error: {text}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"python -m unstuck.tune: interrupted; the finished candidates are kept in "
              f"{a.out}.journal.jsonl: run the same command again to finish", file=sys.stderr)
        return 130
    print(f"wrote {a.out}")
    for c, s in doc["conditions"].items():
        i = doc["provenance"]["chosen"][c]
        sc = doc["provenance"]["candidates"][c][i]
        what = ", ".join(f"{k}={v!r}" for k, v in s.items()) or "the defaults"
        print(f"  {c}: candidate {i} ({sc['found_all']}/{sc['trials']}, median "
              f"{sc['median_steps']}): {what}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
