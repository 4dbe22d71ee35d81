"""Bad input to every public function of the package: a TypeError for a value of the wrong type
and a ValueError for one out of range, each naming the argument (never nanobind's generic
"incompatible function arguments", never an AttributeError from inside), FileNotFoundError for
a missing file, and a message that says which extra brings pandas."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

import unstuck

P = unstuck.DetectorParams


def raises(error, name, call):
    """call() raises `error` whose message starts with the argument's name."""
    with pytest.raises(error) as e:
        call()
    message = str(e.value)
    assert "incompatible function arguments" not in message, message
    assert message.startswith(name) or f"{name}:" in message, message
    return message


@pytest.mark.parametrize(
    "call, error, name",
    [
        # The detectors.
        (lambda: P(dt="0.1"), TypeError, "dt"),
        (lambda: P(k1=True), TypeError, "k1"),
        (lambda: P(lambda_=None), TypeError, "lambda_"),
        (lambda: P(nope=1.0), TypeError, "DetectorParams"),
        (lambda: P(0.1), TypeError, "DetectorParams"),
        (lambda: P(lam=2.0, lambda_=2.0), TypeError, "DetectorParams"),
        (lambda: P(dt=-1.0), ValueError, "dt"),
        (lambda: P().replace(window="1"), TypeError, "window"),
        (lambda: P().replace(tau_sigma=1.5), ValueError, "tau_sigma"),
        (lambda: P().replace(k9=1.0), TypeError, "replace"),
        (lambda: unstuck.DetectorBank("4", 2), TypeError, "n_agents"),
        (lambda: unstuck.DetectorBank(4, 2.0), TypeError, "n_sensors"),
        (lambda: unstuck.DetectorBank(0, 2), ValueError, "n_agents"),
        (lambda: unstuck.DetectorBank(4, 2, {"dt": 1.0}), TypeError, "params"),
        (lambda: unstuck.StasisDetector("3"), TypeError, "n_sensors"),
        (lambda: unstuck.StasisDetector(0), ValueError, "n_sensors"),
        (lambda: unstuck.StasisDetector(2, params=1.0), TypeError, "params"),
        (lambda: unstuck.StasisDetector(2).observe([0.0, 1.0], "0"), TypeError, "reward"),
        (lambda: unstuck.StasisDetector(2).observe([0.0, 1.0], float("nan")), ValueError,
         "reward"),
        (lambda: unstuck.CycleDetector(None), TypeError, "n_sensors"),
        (lambda: unstuck.CycleDetector(2).observe("ab"), TypeError, "sensors"),
        (lambda: unstuck.gate_weight(None, 0.5, 0.5), TypeError, "params"),
        (lambda: unstuck.gate_weight(P(), "0.5", 0.5), TypeError, "sigma"),
        (lambda: unstuck.gate_weight(P(), 0.5, 1.5), ValueError, "c"),
        # Scenarios.
        (lambda: unstuck.Scenario.arena(3), TypeError, "family"),
        (lambda: unstuck.Scenario.arena("maze", seed=-1), ValueError, "seed"),
        (lambda: unstuck.Scenario.arena("maze", seed=2**64), ValueError, "seed"),
        (lambda: unstuck.Scenario.arena("maze", seed=1.5), TypeError, "seed"),
        (lambda: unstuck.Scenario.load(3), TypeError, "path"),
        (lambda: unstuck.Scenario.paper().set(3, 1.0), TypeError, "key"),
        # A trial.
        (lambda: unstuck.run("stasis", seed=-1), ValueError, "seed"),
        (lambda: unstuck.run("stasis", seed=2**64), ValueError, "seed"),
        (lambda: unstuck.run("stasis", seed="1"), TypeError, "seed"),
        (lambda: unstuck.run("stasis", seed=1.0), TypeError, "seed"),
        (lambda: unstuck.run(3), TypeError, "condition"),
        (lambda: unstuck.run("stasis", trial=1.5), TypeError, "trial"),
        (lambda: unstuck.run("stasis", trial=2**40), ValueError, "trial"),
        (lambda: unstuck.run("stasis", max_steps="9"), TypeError, "max_steps"),
        (lambda: unstuck.run("stasis", scenario="paper"), TypeError, "scenario"),
        (lambda: unstuck.run("stasis", starts=None), TypeError, "starts"),
        (lambda: unstuck.run("stasis", trace="yes"), TypeError, "trace"),
        # The experiment.
        (lambda: unstuck.reproduce(scenario="paper"), TypeError, "scenario"),
        (lambda: unstuck.reproduce(scenario=pathlib.Path("paper.toml")), TypeError, "scenario"),
        (lambda: unstuck.reproduce(seed=-1), ValueError, "seed"),
        (lambda: unstuck.reproduce(conditions="stasis"), TypeError, "conditions"),
        (lambda: unstuck.reproduce(conditions=["stasis", 4]), TypeError, "conditions[1]"),
        (lambda: unstuck.reproduce(trials="100"), TypeError, "trials"),
        (lambda: unstuck.reproduce(trials=0), ValueError, "trials"),
        (lambda: unstuck.reproduce(max_steps=2**70), ValueError, "max_steps"),
        (lambda: unstuck.reproduce(lanes=None), TypeError, "lanes"),
        (lambda: unstuck.reproduce(threads=-1), ValueError, "threads"),
        (lambda: unstuck.reproduce(starts=1), TypeError, "starts"),
        (lambda: unstuck.simulation.command_line(seed=-5), ValueError, "seed"),
    ],
)
def test_bad_input_names_the_argument(call, error, name):
    raises(error, name, call)


def test_seed_messages_say_the_range():
    message = raises(ValueError, "seed", lambda: unstuck.run("stasis", seed=-1))
    assert "[0, 2**64)" in message and "-1" in message


def test_scenario_hint_says_how_to_make_one():
    message = raises(TypeError, "scenario", lambda: unstuck.reproduce(scenario="paper"))
    assert "unstuck.Scenario.paper()" in message


def test_a_missing_scenario_file_is_file_not_found(tmp_path):
    missing = tmp_path / "missing.toml"
    for path in (str(missing), missing):  # a str or an os.PathLike
        with pytest.raises(FileNotFoundError) as e:
            unstuck.Scenario.load(path)
        assert e.value.filename == str(missing) and "missing.toml" in str(e.value)
    # An existing file with a bad key is still a ValueError naming it; a Path loads too.
    bad = tmp_path / "bad.toml"
    bad.write_text("[body]\nk_vv = 2\n")
    with pytest.raises(ValueError, match=r"bad\.toml:2"):
        unstuck.Scenario.load(bad)
    good = tmp_path / "good.toml"
    good.write_text(unstuck.Scenario.paper().to_toml())
    assert unstuck.Scenario.load(good) == unstuck.Scenario.paper()


def test_the_largest_seed_runs():
    # 2**64 - 1 is a seed like any other, not an overflow.
    _, summary = unstuck.run("stasis", seed=2**64 - 1, max_steps=10, trace=False)
    assert summary["steps"] == 10
    assert unstuck.Scenario.arena("maze", seed=2**64 - 1).arena_seed == 2**64 - 1


def test_runs_without_pandas_says_which_extra():
    code = ("import sys; sys.modules['pandas'] = None\n"
            "import unstuck\n"
            "r = unstuck.reproduce(conditions=['stasis'], trials=1, max_steps=5)\n"
            "try:\n    r.runs\nexcept ModuleNotFoundError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "pandas" in out and "unstuck[" in out


def test_the_wrong_dtype_hint_runs_on_every_numpy():
    bank = unstuck.DetectorBank(2, 1)
    with pytest.raises(TypeError) as e:
        bank.reset(np.array([1, 0]))
    hint = re.search(r"e\.g\. (numpy\.asarray\(x, dtype=numpy\.\w+\))", str(e.value)).group(1)
    fixed = eval(hint, {"numpy": np, "x": np.array([1, 0])})
    bank.reset(fixed)  # the hint's expression is one the bank takes
