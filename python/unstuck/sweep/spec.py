"""The sweep specification (a TOML file, docs/sweeps.md): read, checked in full before anything
is written, and turned into its variants (one dict of scenario settings each)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from typing import Any, Dict, List, Optional, Tuple

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

import numpy as np

import unstuck
from unstuck._unstuck import _limits

DESIGNS = ("grid", "random", "sobol", "morris")
KEYS = ("design", "seeds", "trials", "max_steps", "conditions", "scenario", "samples",
        "parameters", "starts", "lanes", "sample_seed", "levels")
RANGE_KEYS = ("low", "high", "log")
FAMILY_KEYS = ("family", "seeds")


class SpecError(ValueError):
    """A bad sweep specification: the message names the file and the key."""


@dataclasses.dataclass(frozen=True)
class Parameter:
    key: str                       # a dotted scenario key, as --set takes it
    values: Optional[list] = None  # grid
    low: Optional[float] = None    # sampled designs
    high: Optional[float] = None
    log: bool = False


@dataclasses.dataclass
class Spec:
    path: str
    design: str
    seeds: List[int]
    trials: int
    max_steps: int
    conditions: List[str]
    scenario_name: str            # "paper", the scenario file's path as written in the spec, or
                                  # "FAMILY arenas A, B, ..." for an arena family
    scenario: "unstuck.Scenario"  # the base scenario the settings apply to (for a family: its
                                  # first arena; bases() gives them all)
    parameters: List[Parameter]
    samples: Optional[int]
    starts: str
    lanes: int
    sample_seed: int
    levels: int
    text: str                     # the spec file's text
    # An arena family's arenas: (arena seed, its scenario), as `unstuck arena --family F --seed
    # A` writes it; every variant runs on each. None for a single scenario.
    family: Optional[str] = None
    arenas: Optional[List[Tuple[int, "unstuck.Scenario"]]] = None

    def bases(self) -> List[Tuple[Optional[int], "unstuck.Scenario"]]:
        """The scenarios every variant runs on: the arenas (arena seed, scenario) of a family,
        or the one scenario with no arena seed."""
        return list(self.arenas) if self.arenas is not None else [(None, self.scenario)]

    def variant_count(self) -> int:
        """How many variants the design has, without making them: a grid's product of value
        counts; a random design's samples; Sobol' (first order and total) N (d + 2); Morris
        N trajectories of d + 1 points."""
        d = len(self.parameters)
        if self.design == "grid":
            return math.prod(len(p.values) for p in self.parameters)
        if self.design == "random":
            return self.samples
        return self.samples * (d + 2 if self.design == "sobol" else d + 1)

    def job_count(self) -> int:
        """Variants times arenas times seeds: the jobs the sweep runs (before variants that
        repeat another's settings are merged)."""
        return self.variant_count() * len(self.bases()) * len(self.seeds)

    def problem(self) -> Dict[str, Any]:
        """SALib's problem: the parameters' names and bounds (log10 of them for log = true)."""
        bounds = [[math.log10(p.low), math.log10(p.high)] if p.log else [p.low, p.high]
                  for p in self.parameters]
        return {"num_vars": len(self.parameters), "names": [p.key for p in self.parameters],
                "bounds": bounds}


def _fail(spec_path: str, where: str, what: str):
    raise SpecError(f"{spec_path}: {where}: {what}")


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _seeds(path: str, key: str, seeds: Any, what: str) -> List[int]:
    """A non-empty list of distinct seeds in [0, 2^64)."""
    if not isinstance(seeds, list) or not seeds:
        _fail(path, key, f"expected a non-empty list of {what}")
    for s in seeds:
        if not _is_int(s) or not 0 <= s < 2**64:
            _fail(path, key, f"expected integers in [0, 2^64), got {s!r}")
    if len(set(seeds)) != len(seeds):
        _fail(path, key, "a seed is listed twice")
    return list(seeds)


def load_spec(path: str) -> Spec:
    """Reads and checks a sweep spec; raises SpecError naming the file and key."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise SpecError(f"{path}: cannot read the sweep spec ({e.strerror})") from None
    text = raw.decode("utf-8", errors="replace")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: TOML syntax error: {e}") from None
    return parse_spec(doc, path, text)


def parse_spec(doc: Dict[str, Any], path: str, text: str = "") -> Spec:
    for key in doc:
        if key not in KEYS:
            _fail(path, key, f"unknown key (expected one of: {', '.join(KEYS)})")
    design = doc.get("design")
    if design is None:
        _fail(path, "design", f"missing (expected one of: {', '.join(DESIGNS)})")
    if design not in DESIGNS:
        _fail(path, "design", f"unknown design {design!r} (expected one of: {', '.join(DESIGNS)})")

    seeds = _seeds(path, "seeds", doc.get("seeds", [1]), "experiment seeds")

    def integer(key, default, low, high=None):
        v = doc.get(key, default)
        if not _is_int(v) or v < low or (high is not None and v > high):
            bound = f">= {low}" if high is None else f"in [{low}, {high}]"
            _fail(path, key, f"expected an integer {bound}, got {v!r}")
        return v

    # The limits the CLI and the Python functions apply (unstuck/limits.hpp).
    trials = integer("trials", 100, 1, _limits["trials"])
    max_steps = integer("max_steps", 1_000_000, 1, _limits["max_steps"])
    lanes = integer("lanes", 0, 0, 8)
    if lanes not in (0, 1, 4, 8):
        _fail(path, "lanes", f"expected 0, 1, 4 or 8, got {lanes}")
    sample_seed = integer("sample_seed", 0, 0, 2**32 - 1)
    levels = integer("levels", 4, 2, 1000)
    if levels % 2:
        _fail(path, "levels", f"expected an even number of Morris levels, got {levels}")
    starts = doc.get("starts", "independent")
    if starts not in ("independent", "shared"):
        _fail(path, "starts", f"expected independent or shared, got {starts!r}")

    conditions = doc.get("conditions", ["stasis+cyclic"])
    if not isinstance(conditions, list) or not conditions or \
            not all(isinstance(c, str) for c in conditions):
        _fail(path, "conditions", "expected a non-empty list of condition names")
    if len(set(conditions)) != len(conditions):
        _fail(path, "conditions", "a condition is listed twice")
    for c in conditions:
        try:  # one step of one trial: the extension's own check of the name
            unstuck.reproduce(conditions=[c], trials=1, max_steps=1, threads=1, lanes=1)
        except ValueError as e:
            _fail(path, "conditions", str(e).split(": ", 1)[-1])

    family, arenas = None, None
    scenario_doc = doc.get("scenario", "paper")
    if isinstance(scenario_doc, dict):
        family, arenas = _family(path, scenario_doc)
        scenario = arenas[0][1]
        scenario_name = f"{family} arenas {', '.join(str(a) for a, _ in arenas)}"
    elif not isinstance(scenario_doc, str) or not scenario_doc:
        _fail(path, "scenario", "expected \"paper\", the path of a scenario file or an arena "
                                "family { family = \"maze\", seeds = [1, 2] }")
    elif scenario_doc == "paper":
        scenario_name, scenario = scenario_doc, unstuck.Scenario.paper()
    else:
        scenario_name = scenario_doc
        file = scenario_doc if os.path.isabs(scenario_doc) else \
            os.path.join(os.path.dirname(os.path.abspath(path)), scenario_doc)
        try:
            scenario = unstuck.Scenario.load(file)
        except ValueError as e:
            _fail(path, "scenario", str(e))
    bases = [s for _, s in arenas] if arenas is not None else [scenario]

    sampled = design != "grid"
    samples = None
    if sampled:
        samples = doc.get("samples")
        if not _is_int(samples) or samples < 1:
            _fail(path, "samples", f"expected an integer >= 1 for the {design} design, "
                                   f"got {samples!r}")
        if design == "sobol" and samples & (samples - 1):
            _fail(path, "samples", f"expected a power of 2 for the sobol design (Sobol' "
                                   f"sequences balance at 2^k points), got {samples}")

    params_doc = doc.get("parameters")
    if not isinstance(params_doc, dict) or not params_doc:
        _fail(path, "parameters", "expected a table of at least one scenario key")
    parameters = []
    for key, v in params_doc.items():
        where = f"parameters.{json.dumps(key)}"
        if not sampled:
            if isinstance(v, dict):
                _fail(path, where, "the grid design takes a list of values, not a range")
            if not isinstance(v, list):
                _fail(path, where, f"expected a list of values, got {v!r}")
            if not v:
                _fail(path, where, "empty list of values: the grid would have no variants")
            if len(set(map(repr, v))) != len(v):
                _fail(path, where, "a value is listed twice")
            values = v
            parameters.append(Parameter(key, values=list(v)))
        else:
            if not isinstance(v, dict):
                _fail(path, where, f"the {design} design takes a range "
                                   f"{{ low = ..., high = ... }}, got {v!r}")
            for k in v:
                if k not in RANGE_KEYS:
                    _fail(path, f"{where}.{k}", "unknown key (expected low, high, log)")
            low, high, log = v.get("low"), v.get("high"), v.get("log", False)
            for name, x in (("low", low), ("high", high)):
                if not _is_number(x) or not math.isfinite(x):
                    _fail(path, f"{where}.{name}", f"expected a finite number, got {x!r}")
            if not isinstance(log, bool):
                _fail(path, f"{where}.log", f"expected true or false, got {log!r}")
            if low > high:
                _fail(path, where, f"low > high ({low} > {high})")
            if low == high:
                _fail(path, where, f"low = high ({low}): an empty range")
            if log and low <= 0:
                _fail(path, where, f"log = true needs low > 0, got {low}")
            values = [float(low), float(high)]
            parameters.append(Parameter(key, low=float(low), high=float(high), log=log))
        for value in values:  # the key and each value (or end of the range), as --set checks it
            for base in bases:
                try:
                    base.copy().set(key, value)
                except (ValueError, TypeError) as e:
                    _fail(path, where, str(e) + (f" (in {family} arena {base.arena_seed})"
                                                 if family else ""))
    return Spec(path=path, design=design, seeds=list(seeds), trials=trials, max_steps=max_steps,
                conditions=list(conditions), scenario_name=scenario_name, scenario=scenario,
                parameters=parameters, samples=samples, starts=starts, lanes=lanes,
                sample_seed=sample_seed, levels=levels, text=text, family=family,
                arenas=arenas)


def _family(path: str, doc: Dict[str, Any]) -> Tuple[str, List[Tuple[int, "unstuck.Scenario"]]]:
    """scenario = { family = "maze", seeds = [1, 2] }: the family's arenas of those seeds."""
    for key in doc:
        if key not in FAMILY_KEYS:
            _fail(path, f"scenario.{key}", f"unknown key (expected {', '.join(FAMILY_KEYS)})")
    family = doc.get("family")
    if not isinstance(family, str):
        _fail(path, "scenario.family", f"expected an arena family's name, got {family!r}")
    if family == "paper":
        _fail(path, "scenario.family", "the paper family has one arena: write "
                                       "scenario = \"paper\"")
    seeds = _seeds(path, "scenario.seeds", doc.get("seeds"), "arena seeds")
    arenas = []
    for a in seeds:
        try:
            arenas.append((a, unstuck.Scenario.arena(family, seed=a)))
        except ValueError as e:
            _fail(path, "scenario.family", str(e).split(": ", 1)[-1])
    return family, arenas


def sample_matrix(spec: Spec) -> np.ndarray:
    """The sampled designs' points in SALib's space (log10 for log = true), one row each."""
    problem = spec.problem()
    if spec.design == "random":
        rng = np.random.default_rng(spec.sample_seed)
        lo = np.array([b[0] for b in problem["bounds"]])
        hi = np.array([b[1] for b in problem["bounds"]])
        return lo + (hi - lo) * rng.random((spec.samples, len(lo)))
    if spec.design == "sobol":
        from SALib.sample import sobol
        return sobol.sample(problem, spec.samples, calc_second_order=False, scramble=True,
                            seed=spec.sample_seed)
    from SALib.sample import morris
    return morris.sample(problem, spec.samples, num_levels=spec.levels, seed=spec.sample_seed)


def variants(spec: Spec) -> List[Dict[str, Any]]:
    """Every variant: {key: value} in the spec's key order."""
    keys = [p.key for p in spec.parameters]
    if spec.design == "grid":
        import itertools
        return [dict(zip(keys, combo))
                for combo in itertools.product(*(p.values for p in spec.parameters))]
    x = sample_matrix(spec)
    out = []
    for row in x:
        out.append({p.key: float(10.0 ** v) if p.log else float(v)
                    for p, v in zip(spec.parameters, row)})
    return out


def job_id(spec: Spec, variant: Dict[str, Any], seed: int,
           scenario: Optional["unstuck.Scenario"] = None) -> str:
    """A job's id: a hash of everything its trials depend on (the base scenario, or the arena's
    for a family, the variant's settings, the seed and the run's settings), not of where it sits
    in the sweep."""
    scenario = spec.scenario if scenario is None else scenario
    doc = {"scenario": scenario.to_toml(), "settings": [[k, repr(v)] for k, v in
                                                            variant.items()],
           "seed": seed, "trials": spec.trials, "max_steps": spec.max_steps,
           "conditions": spec.conditions, "starts": spec.starts}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:20]
