"""python tools/gate_share.py (docs/benchmark.md, "Tuned on the task families"): the share of
steps a condition's gate is open, from `unstuck run --trace`, at the defaults and at a tuned
setting. Known answers: the reactive agent's gate never opens, nor a gate whose w_max is 0; the
median steps are the trials' own."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import REPO

TOOL = REPO / "tools" / "gate_share.py"


def gate_share(unstuck_bin, *args):
    return subprocess.run([sys.executable, str(TOOL), "--unstuck", str(unstuck_bin), *args],
                          capture_output=True, text=True, timeout=300)


def rows(out: str) -> dict:
    """The table's rows: setting -> (trials, median steps, share)."""
    got = {}
    for line in out.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        got[cells[0]] = (int(cells[1]), float(cells[2].replace(",", "")), float(cells[3]))
    return got


@pytest.fixture(scope="module")
def arenas(unstuck_bin, tmp_path_factory):
    d = tmp_path_factory.mktemp("gate_share")
    for seed in (3, 4):
        r = subprocess.run([str(unstuck_bin), "arena", "--family", "sparse", "--seed", str(seed),
                            "--write", str(d / f"sparse-{seed}.toml")],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    return d


def test_known_answers_and_the_trials_own_steps(unstuck_bin, arenas, tmp_path):
    settings = tmp_path / "tuned.json"
    settings.write_text(json.dumps({"unstuck_settings": 1, "conditions": {
        "stasis+cyclic": {"detectors.gate.w_max": 0}}}))
    common = ["--arenas", str(arenas), "--trials", "2", "--max-steps", "3000"]
    r = gate_share(unstuck_bin, *common, "--condition", "stasis+cyclic", "--settings",
                   str(settings))
    assert r.returncode == 0, r.stderr
    got = rows(r.stdout)
    assert set(got) == {"defaults", "tuned"}
    assert got["defaults"][0] == got["tuned"][0] == 4  # 2 arenas x 2 trials
    assert 0 < got["defaults"][2] <= 1  # the stasis detector opens the gate at times
    assert got["tuned"][2] == 0  # w_max 0: the gate never opens
    reactive = rows(gate_share(unstuck_bin, *common, "--condition", "reactive").stdout)
    assert list(reactive) == ["defaults"] and reactive["defaults"][2] == 0
    # The median steps are those of `unstuck run` for the same trials.
    steps = []
    for scenario in sorted(arenas.glob("*.toml")):
        for t in range(2):
            out = subprocess.run([str(unstuck_bin), "run", "--scenario", str(scenario),
                                  "--condition", "reactive", "--seed", "1", "--trial", str(t),
                                  "--starts", "shared", "--max-steps", "3000", "--trace", "-"],
                                 capture_output=True, text=True, check=True).stdout
            steps.append(int(out.strip().splitlines()[-1].split(",")[0]))
    steps.sort()
    assert abs(reactive["defaults"][1] - (steps[1] + steps[2]) / 2) <= 0.5  # printed whole


@pytest.mark.parametrize("extra, says", [
    (["--trials", "0"], "--trials: expected at least 1"),
    (["--arenas", "/nonexistent"], "--arenas: no scenario files"),
    (["--settings", "/nonexistent.json"], "--settings: /nonexistent.json"),
])
def test_bad_arguments_exit_two_naming_them(unstuck_bin, arenas, extra, says):
    args = ["--arenas", str(arenas), "--condition", "stasis+cyclic", *extra]
    r = gate_share(unstuck_bin, *args)
    assert r.returncode == 2 and says in r.stderr, r.stderr
