"""unstuck.run_trial and unstuck.run_experiment against the CLI: `unstuck run` and the
results.json of `unstuck reproduce` with the same settings."""

from __future__ import annotations

import json
import re
import subprocess

import pytest

import unstuck

RUN_KEYS = ["trial", "seed", "start_seed", "found_all", "steps", "patches_eaten", "failure"]


@pytest.mark.parametrize("condition, trial, starts",
                         [("stasis+cyclic", 0, "independent"), ("reactive", 2, "shared"),
                          ("stasis", 1, "independent")])
def test_run_trial_is_unstuck_run(unstuck_bin, condition, trial, starts):
    max_steps = 30_000
    mine = unstuck.run_trial(condition, seed=5, trial=trial, max_steps=max_steps, starts=starts)
    out = subprocess.run(
        [str(unstuck_bin), "run", "--condition", condition, "--seed", "5", "--trial", str(trial),
         "--max-steps", str(max_steps), "--starts", starts],
        check=True, capture_output=True, text=True, timeout=120).stdout
    assert mine["condition"] == condition and mine["trial"] == trial
    assert f"trial seed {mine['seed']})" in out
    assert f"start seed {mine['start_seed']})" in out
    assert re.search(rf"^steps\s+{mine['steps']}$", out, re.M)
    assert re.search(rf"^found all\s+{'yes' if mine['found_all'] else 'no'}", out, re.M)
    assert re.search(rf"^patches eaten\s+{mine['patches_eaten']} of 4$", out, re.M)


def test_run_experiment_is_unstuck_reproduce(unstuck_bin, tmp_path):
    settings = dict(trials=4, seed=9, max_steps=20_000, conditions=["reactive", "stasis+cyclic"])
    mine = unstuck.run_experiment(**settings, threads=1, lanes=1)
    subprocess.run(
        [str(unstuck_bin), "reproduce", "--trials", "4", "--seed", "9", "--max-steps", "20000",
         "--conditions", "reactive,stasis+cyclic", "--out", str(tmp_path / "out")],
        check=True, capture_output=True, timeout=300)
    theirs = json.loads((tmp_path / "out/results.json").read_text())
    for key in ("seed", "trials", "max_steps", "starts", "total_steps"):
        assert mine[key] == theirs[key], key
    assert [c["name"] for c in mine["conditions"]] == ["reactive", "stasis+cyclic"]
    for a, b in zip(mine["conditions"], theirs["conditions"]):
        for key in ("name", "trials", "found_all", "mean_steps", "sd_steps"):
            assert a[key] == b[key], (a["name"], key)
        assert [[r[k] for k in RUN_KEYS] for r in a["runs"]] == \
            [[r[k] for k in RUN_KEYS] for r in b["runs"]]
    for a, b in zip(mine["comparisons"], theirs["comparisons"]):
        assert [a[k] for k in ("a", "b", "t", "df", "p")] == [b[k] for k in ("a", "b", "t", "df", "p")]
    # Threads and lanes do not change the results.
    again = unstuck.run_experiment(**settings, threads=2, lanes=0)
    assert [c["runs"] for c in again["conditions"]] == [c["runs"] for c in mine["conditions"]]


@pytest.mark.parametrize(
    "call, message",
    [(lambda: unstuck.run_trial("lazy"), r"^condition: unknown condition 'lazy'"),
     (lambda: unstuck.run_trial("stasis", starts="same"), r"^starts: unknown start mode 'same'"),
     (lambda: unstuck.run_trial("stasis", trial=-1), r"^trial: expected a value >= 0, got -1$"),
     (lambda: unstuck.run_trial("stasis", max_steps=0), r"^max_steps: expected a value >= 1"),
     (lambda: unstuck.run_experiment(conditions=["stasis", "x"]),
      r"^conditions: unknown condition 'x'"),
     (lambda: unstuck.run_experiment(trials=0), r"trials")],
)
def test_bad_arguments_are_value_errors_naming_them(call, message):
    with pytest.raises(ValueError, match=message):
        call()
