"""python -m unstuck.tune: the design, the objective and the search on synthetic problems with
known answers; the real command on a tiny budget (equal budget per condition, the same file at
any worker count, the file unstuck benchmark --settings reads, interruption kept); bad input
exits 2 naming the flag, and the package's function raises the right type."""

from __future__ import annotations

import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import unstuck
from unstuck import tune


def test_latin_hypercube_has_one_point_in_every_stratum_and_is_seeded():
    p = tune.latin_hypercube(31, 4, seed=7)
    assert p.shape == (31, 4)
    assert ((p >= 0) & (p < 1)).all()
    for d in range(4):
        assert sorted(np.floor(p[:, d] * 31).astype(int)) == list(range(31))
    assert (tune.latin_hypercube(31, 4, seed=7) == p).all()
    assert not (tune.latin_hypercube(31, 4, seed=8) == p).all()


def test_candidates_are_the_defaults_then_the_same_points_for_every_condition():
    space = {"a": [tune.Param("x", 0.0, 10.0)],
             "b": [tune.Param("y", 1.0, 100.0, log=True), tune.Param("z", -1.0, 1.0)]}
    c = tune.candidates(space, 9, seed=3)
    assert [len(v) for v in c.values()] == [9, 9]  # the same budget for every condition
    assert c["a"][0] == {} and c["b"][0] == {}
    u = tune.latin_hypercube(8, 2, seed=3)
    for i in range(8):
        # The same unit coordinate, mapped into each condition's own range.
        assert c["a"][i + 1]["x"] == pytest.approx(10 * u[i, 0], rel=1e-3)
        assert c["b"][i + 1]["y"] == pytest.approx(10 ** (2 * u[i, 0]), rel=1e-3)
        assert c["b"][i + 1]["z"] == pytest.approx(-1 + 2 * u[i, 1], abs=1e-3)


def test_score_and_choose_follow_the_objective():
    rows = [{"condition": "a", "trials": 10, "found_all": 10, "median_steps": 300.0},
            {"condition": "a", "trials": 10, "found_all": 9, "median_steps": None},
            {"condition": "a", "trials": 10, "found_all": 10, "median_steps": 100.0},
            {"condition": "b", "trials": 10, "found_all": 1, "median_steps": None}]
    s = tune.score(rows, "a")
    assert (s["trials"], s["found_all"], s["median_steps"]) == (30, 29, 300.0)
    assert tune.score(rows, "b")["median_steps"] is None
    # Found all first; then the median; then the lower index.
    scores = [{"found_all": 5, "median_steps": 10.0}, {"found_all": 6, "median_steps": None},
              {"found_all": 6, "median_steps": 900.0}, {"found_all": 6, "median_steps": 900.0}]
    assert tune.choose(scores) == 2
    assert tune.choose([{"found_all": 3, "median_steps": None}] * 3) == 0


@pytest.mark.parametrize("budget", [17, 33])
def test_the_search_finds_the_known_best_setting_of_a_synthetic_problem(budget):
    # Condition "peak": all trials find all food only within 0.05 of x* = 0.37 (else half);
    # among those, the median time grows with the distance to x*: the best candidate is the
    # one nearest x*, and the Latin hypercube puts one within a stratum (1/(budget-1)) of it.
    # Condition "flat" ties everywhere: its defaults (candidate 0) win.
    space = {"peak": [tune.Param("x", 0.0, 1.0)], "flat": [tune.Param("y", 0.0, 1.0)]}
    seen = []

    def evaluate(i, settings):
        seen.append((i, settings))
        x = settings["peak"].get("x", 0.9)  # the defaults: x = 0.9
        near = abs(x - 0.37) < 0.05
        return {"peak": {"trials": 20, "found_all": 20 if near else 10,
                         "median_steps": 1000 + 1e4 * abs(x - 0.37)},
                "flat": {"trials": 20, "found_all": 20, "median_steps": 500.0}}

    r = tune.search(space, budget, 11, evaluate)
    assert [i for i, _ in seen] == list(range(budget))  # every candidate once, in order
    xs = [c.get("x", 0.9) for c in r["candidates"]["peak"]]
    best = min(range(budget), key=lambda i: abs(xs[i] - 0.37))
    assert r["chosen"]["peak"] == best
    assert abs(xs[best] - 0.37) < 1 / (budget - 1) + 1e-3
    assert r["chosen"]["flat"] == 0
    assert all(len(r["scores"][c]) == budget for c in space)


def tiny(tmp_path, name, *extra):
    return [sys.executable, "-m", "unstuck.tune", "--out", str(tmp_path / name), "--budget", "3",
            "--families", "clutter", "--arenas", "1", "--trials", "2", "--max-steps", "8000",
            "--conditions", "random,reward-timeout,progress+recovery", "--held-out-arenas", "3",
            *extra]


def comparable(doc):
    doc = json.loads(json.dumps(doc))
    doc["provenance"].pop("command")
    return doc


def test_the_command_tunes_on_an_equal_budget_and_the_benchmark_takes_its_file(
        tmp_path, unstuck_bin):
    one = subprocess.run(tiny(tmp_path, "one.json", "--workers", "1"), capture_output=True,
                         text=True, timeout=600)
    assert one.returncode == 0, one.stderr
    two = subprocess.run(tiny(tmp_path, "two.json", "--workers", "2"), capture_output=True,
                         text=True, timeout=600)
    assert two.returncode == 0, two.stderr
    a = json.loads((tmp_path / "one.json").read_text())
    b = json.loads((tmp_path / "two.json").read_text())
    # Deterministic for its seeds at any worker count.
    assert comparable(a) == comparable(b)
    assert not (tmp_path / "one.json.journal.jsonl").exists()
    prov = a["provenance"]
    assert a["unstuck_settings"] == 1
    assert set(a["conditions"]) == {"random", "reward-timeout", "progress+recovery"}
    # The same budget for every condition: the same candidates count, trials, arenas, steps.
    assert prov["budget"]["candidates_per_condition"] == 3
    for c, cands in prov["candidates"].items():
        assert len(cands) == 3
        assert [x["trials"] for x in cands] == [2, 2, 2]
        assert cands[0]["settings"] == {}
        assert set(cands[1]["settings"]) == {p.key for p in tune.SPACE[c]}
        assert a["conditions"][c] == cands[prov["chosen"][c]]["settings"]
        assert prov["chosen"][c] == tune.choose(cands)
    assert prov["budget"]["trials_per_condition"] == 3 * 2
    # Training arenas are not the held-out benchmark's.
    held = unstuck.benchmark(families=["clutter"], arenas=3, trials=1, max_steps=1,
                             conditions=["reactive"], seed=1)
    assert not set(prov["training"]["arena_seeds"]["clutter"]) & \
        {x["arena_seed"] for x in held["arenas"]}
    # The candidates' scores are those of the benchmark at their settings.
    c = "reward-timeout"
    i = 1
    settings = [f"{c}:{k}={v!r}" for k, v in prov["candidates"][c][i]["settings"].items()]
    doc = unstuck.benchmark(families=["clutter"], arenas=1, trials=2, max_steps=8000, seed=1001,
                            conditions=[c], settings=settings)
    assert tune.score(doc["rows"], c) == {k: prov["candidates"][c][i][k] for k in
                                          ("trials", "found_all", "rate", "median_steps")}
    # unstuck benchmark --settings runs every condition with its tuned constants.
    out = tmp_path / "bench"
    r = subprocess.run([str(unstuck_bin), "benchmark", "--families", "clutter", "--arenas", "1",
                        "--trials", "2", "--max-steps", "8000", "--conditions",
                        "random,reward-timeout,progress+recovery", "--settings",
                        str(tmp_path / "one.json"), "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    bench = json.loads((out / "benchmark.json").read_text())
    for row in bench["rows"]:
        tuned = a["conditions"][row["condition"]]
        assert row["settings"] == [f"{k}={v!r}" for k, v in tuned.items()]


def test_an_interrupted_tuning_keeps_its_candidates_and_the_same_command_finishes(tmp_path):
    # A journal of the first candidate, as an interrupted run leaves it; the rerun takes it.
    args = tiny(tmp_path, "t.json", "--workers", "2")
    full = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert full.returncode == 0, full.stderr
    whole = json.loads((tmp_path / "t.json").read_text())
    header = {"unstuck_tune_journal": 1, "version": unstuck.__version__, "config": {
        "budget": 3, "design": "latin-hypercube", "design_seed": 1, "families": ["clutter"],
        "arenas_per_family": 1, "trials": 2, "max_steps": 8000, "seed": 1001, "starts": "shared",
        "conditions": ["random", "reward-timeout", "progress+recovery"],
        "space": whole["provenance"]["space"]}}
    first = {c: {k: v[0][k] for k in ("trials", "found_all", "rate", "median_steps")}
             for c, v in whole["provenance"]["candidates"].items()}
    # A doctored first candidate shows the journal is what the rerun uses.
    first["random"]["found_all"] = 0
    first["random"]["rate"] = 0.0
    (tmp_path / "u.json.journal.jsonl").write_text(
        json.dumps(header) + "\n" + json.dumps({"candidate": 0, "scores": first}) + "\n")
    again = subprocess.run(tiny(tmp_path, "u.json", "--workers", "2"), capture_output=True,
                           text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "candidate 0 of 0-2: from the journal" in again.stdout
    resumed = json.loads((tmp_path / "u.json").read_text())
    assert resumed["provenance"]["candidates"]["random"][0]["found_all"] == 0
    assert resumed["provenance"]["candidates"]["reward-timeout"] == \
        whole["provenance"]["candidates"]["reward-timeout"]
    assert not (tmp_path / "u.json.journal.jsonl").exists()
    # A journal of other settings is refused, naming it.
    (tmp_path / "v.json.journal.jsonl").write_text(json.dumps({"other": 1}) + "\n")
    r = subprocess.run(tiny(tmp_path, "v.json"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 2
    assert "v.json.journal.jsonl: the journal of a tuning with other settings" in r.stderr


@pytest.mark.parametrize("extra, says", [
    (["--budget", "0"], "--budget: expected at least 1, got 0"),
    (["--arenas", "0"], "--arenas: expected at least 1"),
    (["--families", "paper,maze"], "--families: the paper family's one arena is a held-out"),
    (["--families", "swamp"], "families: unknown arena family 'swamp'"),
    (["--conditions", "reactive"], "--conditions: no search space for 'reactive'"),
    (["--conditions", "levy,levy"], "--conditions: expected each condition once"),
    (["--seed", "1", "--held-out-seed", "1"], "--seed: training arenas"),
    (["--budget", "x"], "--budget: invalid int value"),
])
def test_bad_input_exits_two_naming_the_flag(tmp_path, extra, says):
    args = tiny(tmp_path, "bad.json") + extra
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert says in r.stderr
    assert not (tmp_path / "bad.json").exists()


def test_an_existing_file_that_is_not_a_tuned_settings_file_is_kept(tmp_path):
    (tmp_path / "mine.json").write_text('{"precious": true}')
    r = subprocess.run(tiny(tmp_path, "mine.json"), capture_output=True, text=True, timeout=300)
    assert r.returncode == 2
    assert "is not a tuned-settings file" in r.stderr
    assert (tmp_path / "mine.json").read_text() == '{"precious": true}'


def test_the_function_raises_the_right_types(tmp_path):
    with pytest.raises(TypeError, match=r"^budget: expected an int, got float"):
        tune.run(out=str(tmp_path / "x.json"), budget=2.5)
    with pytest.raises(ValueError, match=r"^trials: expected at least 1, got 0"):
        tune.run(out=str(tmp_path / "x.json"), trials=0)
    with pytest.raises(TypeError, match=r"^out: expected a path"):
        tune.run(out=3)
    with pytest.raises(ValueError, match=r"^scores: expected at least one"):
        tune.choose([])
    assert math.isfinite(tune.SPACE["levy"][1].value(0.5))
    assert not os.path.exists(tmp_path / "x.json")


EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "benchmark"


@pytest.mark.parametrize("name", ["tuned.json", "tasks-tuned.json"])
def test_the_repositorys_tuned_files_are_the_tuners_choice_and_the_benchmark_reads_them(
        name, unstuck_bin, tmp_path):
    """examples/benchmark/'s files (docs/benchmark.md's tuned runs): each condition's settings are
    its candidate that choose() picks from the scores the file records, on the same budget for
    every condition, and `unstuck benchmark --settings` runs them."""
    doc = json.loads((EXAMPLES / name).read_text())
    p = doc["provenance"]
    sizes = {len(c) for c in p["candidates"].values()}
    assert sizes == {p["budget"]["candidates_per_condition"]}
    for condition, candidates in p["candidates"].items():
        best = tune.choose(candidates)
        assert p["chosen"][condition] == best, condition
        assert doc["conditions"].get(condition, {}) == candidates[best]["settings"], condition
        assert candidates[0]["settings"] == {}  # candidate 0: the defaults
    families = p["training"]["families"]
    r = subprocess.run([str(unstuck_bin), "benchmark", "--families", families[0], "--arenas", "1",
                        "--trials", "1", "--max-steps", "2000", "--conditions",
                        ",".join(p["candidates"]), "--settings", str(EXAMPLES / name),
                        "--out", str(tmp_path / "b")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    settings = json.loads((tmp_path / "b" / "benchmark.json").read_text())["condition_settings"]
    for condition, values in doc["conditions"].items():
        assert len(settings.get(condition, [])) == len(values), condition  # {}: its defaults
