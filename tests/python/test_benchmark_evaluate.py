"""unstuck.benchmark and unstuck.evaluate against the CLI: the same small arguments give the same
benchmark.json and detectors.json (parsed), but for the clock and the command line; and bad
arguments raise TypeError or ValueError naming them."""

from __future__ import annotations

import json
import shlex
import subprocess

import pytest

import unstuck

# What differs between two runs of the same benchmark: the clock, and how it was asked for.
VOLATILE = {"wall_seconds", "command"}


def cli(unstuck_bin, *args, timeout=300):
    return subprocess.run([str(unstuck_bin), *args], check=True, capture_output=True, text=True,
                          timeout=timeout).stdout


def without(doc, keys):
    return {k: v for k, v in doc.items() if k not in keys}


def test_benchmark_is_unstuck_benchmark(unstuck_bin, tmp_path):
    mine = unstuck.benchmark(families=["paper", "maze"], arenas=2, trials=2, max_steps=3000,
                             seed=4, conditions=["reactive", "stasis+cyclic"],
                             settings=["body.k_v=1.2"], threads=2, lanes=1)
    words = shlex.split(mine["command"])
    assert words[:2] == ["unstuck", "benchmark"]
    assert "--set" in words and "body.k_v=1.2" in words
    cli(unstuck_bin, *words[1:], "--out", str(tmp_path / "out"))
    theirs = json.loads((tmp_path / "out/benchmark.json").read_text())
    assert list(mine) == list(theirs)
    assert without(mine, VOLATILE) == without(theirs, VOLATILE)
    assert [a["family"] for a in mine["arenas"]] == ["paper", "maze", "maze"]
    assert mine["total_steps"] > 0
    # Threads and lanes change nothing; the settings do.
    again = unstuck.benchmark(families=["paper", "maze"], arenas=2, trials=2, max_steps=3000,
                              seed=4, conditions=["reactive", "stasis+cyclic"],
                              settings=["body.k_v=1.2"], threads=1, lanes=0)
    assert without(again, VOLATILE) == without(mine, VOLATILE)
    plain = unstuck.benchmark(families=["paper", "maze"], arenas=2, trials=2, max_steps=3000,
                              seed=4, conditions=["reactive", "stasis+cyclic"], threads=2)
    assert [a["scenario_hash"] for a in plain["arenas"]] != \
        [a["scenario_hash"] for a in mine["arenas"]]


@pytest.mark.parametrize("starts", ["shared", "independent"])
def test_benchmark_starts_and_settings_file_are_the_clis(unstuck_bin, tmp_path, starts):
    # starts= is --starts: the same benchmark.json as the CLI's, paired or not; settings_file=
    # and CONDITION:KEY=VALUE settings are --settings and --set, each condition's rows run with
    # its own.
    tuned = tmp_path / "tuned.json"
    tuned.write_text(json.dumps({"unstuck_settings": 1, "conditions": {
        "stasis+cyclic": {"detectors.gate.w_max": 5.5}}, "provenance": {"budget": 1}}))
    kwargs = dict(families=["paper", "clutter"], arenas=1, trials=3, max_steps=20000, seed=2,
                  conditions=["random", "stasis+cyclic"], threads=2, starts=starts)
    mine = unstuck.benchmark(settings_file=tuned, settings=["random:conditions.random_weight=7"],
                             **kwargs)
    words = shlex.split(mine["command"])
    assert ("--starts" in words) == (starts == "independent")
    cli(unstuck_bin, *words[1:], "--out", str(tmp_path / "out"))
    theirs = json.loads((tmp_path / "out/benchmark.json").read_text())
    assert without(mine, VOLATILE) == without(theirs, VOLATILE)
    assert mine["starts"] == starts
    assert mine["condition_settings"] == {"random": ["conditions.random_weight=7"],
                                          "stasis+cyclic": ["detectors.gate.w_max=5.5"]}
    for row in mine["rows"]:
        assert row["settings"] == mine["condition_settings"][row["condition"]]
        assert ("--starts shared" in row["command"]) == (starts == "shared")
    # Paired starts are a different set of trials from independent ones.
    other = unstuck.benchmark(**{**kwargs, "starts": "independent" if starts == "shared"
                                 else "shared"})
    assert [r["mean_steps"] for r in other["rows"]] != [r["mean_steps"] for r in mine["rows"]]
    with pytest.raises(ValueError, match=r"^starts: expected 'shared' or 'independent'"):
        unstuck.benchmark(**{**kwargs, "starts": "paired"})
    with pytest.raises(TypeError, match=r"^starts: expected"):
        unstuck.benchmark(**{**kwargs, "starts": 1})
    with pytest.raises(TypeError, match=r"^settings_file: expected a path"):
        unstuck.benchmark(**kwargs, settings_file=3)
    bad = tmp_path / "bad.json"
    bad.write_text('{"unstuck_settings": 1, "conditions": {"random": {"body.nope": 1}}}')
    with pytest.raises(ValueError, match=r"^settings_file .*bad\.json: conditions\.random: "
                                         r"body\.nope=1"):
        unstuck.benchmark(**kwargs, settings_file=bad)


def test_evaluate_is_unstuck_evaluate(unstuck_bin, tmp_path):
    scenario = unstuck.Scenario.paper().set("detectors.gate.tau_sigma", 0.4)
    mine = unstuck.evaluate(families=["paper", "maze"], arenas=1, trials=2, seed=3,
                            max_steps=4000, horizons=[30, 120], bootstrap=50, scenario=scenario,
                            threads=2)
    words = shlex.split(mine["command"])
    assert words[:2] == ["unstuck", "evaluate"]
    cli(unstuck_bin, *words[1:], "--out", str(tmp_path / "out"))
    theirs = json.loads((tmp_path / "out/detectors.json").read_text())
    assert list(mine) == list(theirs)
    assert without(mine, {"command"}) == without(theirs, {"command"})
    assert mine["traces"] == 8  # 2 arenas, 2 agents, 2 trials
    assert mine["labelling"]["rule"] == "outcome"
    assert mine["labelling"]["horizons_s"] == [30.0, 120.0]
    assert [a["name"] for a in mine["agents"]] == ["reactive", "reactive+noise"]
    stasis = next(d for d in mine["detectors"] if d["name"] == "stasis")
    assert stasis["default_threshold"] == 0.4  # the scenario's tau_sigma
    assert [row["horizon_s"] for row in stasis["at_default"]] == [30.0, 120.0]
    again = unstuck.evaluate(families=["paper", "maze"], arenas=1, trials=2, seed=3,
                             max_steps=4000, horizons=[30, 120], bootstrap=50, scenario=scenario,
                             threads=1)
    assert without(again, {"command"}) == without(mine, {"command"})


@pytest.mark.parametrize(
    "call, error, message",
    [(lambda: unstuck.benchmark(families=["paper", "cave"]), ValueError,
      r"^families: unknown arena family 'cave'"),
     (lambda: unstuck.benchmark(families=["maze", "maze"]), ValueError,
      r"^families: expected each family once"),
     (lambda: unstuck.benchmark(families="maze"), TypeError, r"^families: expected a list"),
     (lambda: unstuck.benchmark(arenas=0), ValueError, r"^arenas: expected at least 1, got 0"),
     (lambda: unstuck.benchmark(trials="2"), TypeError, r"^trials: expected an int, got str"),
     (lambda: unstuck.benchmark(conditions=["x"]), ValueError,
      r"^conditions: unknown condition 'x'"),
     (lambda: unstuck.benchmark(conditions=[]), ValueError,
      r"^conditions: expected at least one condition"),
     (lambda: unstuck.benchmark(lanes=3, arenas=1, trials=1), ValueError,
      r"^lanes: expected 0, 1, 4 or 8"),
     (lambda: unstuck.benchmark(settings=["body.nope=1"]), ValueError, r"body\.nope"),
     (lambda: unstuck.benchmark(seed=-1), ValueError, r"^seed: expected at least 0"),
     (lambda: unstuck.evaluate(horizons=[0]), ValueError, r"^horizons: expected seconds"),
     (lambda: unstuck.evaluate(horizons=[300, 60]), ValueError,
      r"^horizons: expected ascending values"),
     (lambda: unstuck.evaluate(horizons="60"), TypeError, r"^horizons: expected a list"),
     (lambda: unstuck.evaluate(horizons=["60"]), TypeError, r"^horizons: expected numbers"),
     (lambda: unstuck.evaluate(max_steps=1000), ValueError,
      r"^max_steps: expected at least twice the longest horizon \(20000 steps\), got 1000"),
     (lambda: unstuck.evaluate(families=["cave"]), ValueError,
      r"^families: unknown arena family 'cave'"),
     (lambda: unstuck.evaluate(bootstrap=-1), ValueError, r"^bootstrap: expected at least 0"),
     (lambda: unstuck.evaluate(conditions=["stasis", "x"]), ValueError,
      r"^conditions: unknown condition 'x'"),
     (lambda: unstuck.evaluate(conditions=["stasis", "stasis"]), ValueError,
      r"^conditions: expected each condition once, got 'stasis' twice"),
     (lambda: unstuck.benchmark(conditions=["levy", "levy"], arenas=1, trials=1), ValueError,
      r"^conditions: expected each condition once, got 'levy' twice"),
     (lambda: unstuck.evaluate(trials=10**9), ValueError, r"^trials: expected a value in \[1, "),
     (lambda: unstuck.evaluate(threads=1.5), TypeError, r"^threads: expected an int, got float"),
     (lambda: unstuck.evaluate(scenario="paper"), TypeError,
      r"^scenario: expected an unstuck.Scenario")],
)
def test_bad_arguments_name_them(call, error, message):
    with pytest.raises(error, match=message):
        call()
