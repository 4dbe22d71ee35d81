"""unstuck.Scenario, unstuck.run and unstuck.reproduce against the CLI: `unstuck run --trace`,
`unstuck scenario --write` and the results.json of `unstuck reproduce`, with the same --set
settings."""

from __future__ import annotations

import copy
import csv
import json
import pickle
import re
import shlex
import subprocess
import threading
import time

import numpy as np
import pytest

import unstuck

RUN_KEYS = ["trial", "seed", "start_seed", "found_all", "steps", "patches_eaten", "failure"]
# What differs between two runs of the same experiment: the clock, and how it was asked for.
VOLATILE = {"wall_seconds", "steps_per_second", "threads", "command"}


def cli(unstuck_bin, *args, timeout=300):
    return subprocess.run([str(unstuck_bin), *args], check=True, capture_output=True, text=True,
                          timeout=timeout).stdout


@pytest.mark.parametrize("condition, trial, starts, settings",
                         [("stasis+cyclic", 0, "independent", []),
                          ("reactive", 2, "shared", []),
                          ("stasis", 1, "independent",
                           [("detectors.stasis.k1", 0.12), ("body.k_v", "1.2")])])
def test_run_is_unstuck_run_with_its_trace(unstuck_bin, tmp_path, condition, trial, starts,
                                           settings):
    max_steps = 20_000
    scenario = unstuck.Scenario.paper()
    for key, value in settings:
        scenario.set(key, value)
    trace, summary = unstuck.run(condition, seed=5, trial=trial, scenario=scenario,
                                 max_steps=max_steps, starts=starts)
    sets = [w for s in scenario.settings for w in ("--set", s)]
    out = cli(unstuck_bin, "run", "--condition", condition, "--seed", "5", "--trial", str(trial),
              "--max-steps", str(max_steps), "--starts", starts, *sets,
              "--trace", str(tmp_path / "trace.csv"))
    assert summary["condition"] == condition and summary["trial"] == trial
    assert f"trial seed {summary['seed']})" in out
    assert f"start seed {summary['start_seed']})" in out
    assert re.search(rf"^steps\s+{summary['steps']}$", out, re.M)
    assert re.search(rf"^found all\s+{'yes' if summary['found_all'] else 'no'}", out, re.M)
    assert re.search(rf"^patches eaten\s+{summary['patches_eaten']} of 4$", out, re.M)
    if not summary["found_all"]:
        assert re.search(rf"^failure\s+{summary['failure']}\b", out, re.M)
    with open(tmp_path / "trace.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(trace) == header
    assert len(body) == summary["steps"] + 1 == len(trace["step"])
    for i, name in enumerate(header):
        # The CSV holds shortest round-trip decimals: parsing them gives the same bits.
        theirs = np.array([float(r[i]) for r in body])
        assert np.array_equal(trace[name].astype(np.float64), theirs), name
    assert trace["step"].dtype == np.int64 and trace["x"].dtype == np.float64


def test_run_without_trace_gives_the_same_summary():
    trace, a = unstuck.run("stasis+cyclic", seed=3, max_steps=30_000)
    none, b = unstuck.run("stasis+cyclic", seed=3, max_steps=30_000, trace=False)
    assert none is None and a == b
    assert trace["x"][0] == a["start"][0] and trace["heading"][-1] == a["end"][2]


def test_reproduce_is_unstuck_reproduce_set(unstuck_bin, tmp_path):
    scenario = unstuck.Scenario.paper().set("detectors.gate.tau_sigma", 0.3) \
                                       .set("detectors.stasis.k1", "0.12")
    mine = unstuck.reproduce(conditions=["reactive", "stasis+cyclic"], seed=9, trials=4,
                             max_steps=20_000, scenario=scenario, threads=1, lanes=1)
    # The command it records is the CLI's, and the CLI gives the same document.
    words = shlex.split(mine["command"])
    assert words[:2] == ["unstuck", "reproduce"]
    assert "--set" in words and "detectors.gate.tau_sigma=0.3" in words
    cli(unstuck_bin, *words[1:], "--out", str(tmp_path / "out"))
    theirs = json.loads((tmp_path / "out/results.json").read_text())
    assert list(mine) == list(theirs)
    assert {k: v for k, v in mine.items() if k not in VOLATILE} == \
        {k: v for k, v in theirs.items() if k not in VOLATILE}
    assert [c["name"] for c in mine["conditions"]] == ["reactive", "stasis+cyclic"]
    # The settings count: without them the trials differ.
    plain = unstuck.reproduce(conditions=["stasis+cyclic"], seed=9, trials=4, max_steps=20_000)
    assert plain["scenario_hash"] != mine["scenario_hash"]
    assert [r["steps"] for r in plain["conditions"][0]["runs"]] != \
        [r["steps"] for r in mine["conditions"][1]["runs"]]
    # Threads and lanes do not change the results.
    again = unstuck.reproduce(conditions=["reactive", "stasis+cyclic"], seed=9, trials=4,
                              max_steps=20_000, scenario=scenario, threads=2, lanes=0)
    assert again["conditions"] == mine["conditions"]
    assert again["comparisons"] == mine["comparisons"]


def test_reproduce_runs_as_a_data_frame():
    pandas = pytest.importorskip("pandas")
    r = unstuck.reproduce(conditions=["stasis", "stasis+cyclic"], seed=2, trials=3,
                          max_steps=15_000)
    df = r.runs
    assert isinstance(df, pandas.DataFrame) and len(df) == 6
    assert list(df.columns) == ["condition", *RUN_KEYS]
    for c in r["conditions"]:
        part = df[df.condition == c["name"]]
        assert part.steps.tolist() == [run["steps"] for run in c["runs"]]
        assert int(part.found_all.sum()) == c["found_all"]


def test_scenario_load_and_write_agree_with_the_cli(unstuck_bin, tmp_path):
    path = tmp_path / "s.toml"
    cli(unstuck_bin, "scenario", "--write", str(path), "--set", "body.k_v=1.3",
        "--set", "arena.patches[1].size=2")
    loaded = unstuck.Scenario.load(str(path))
    assert loaded.source == str(path) and loaded.settings == []
    made = unstuck.Scenario.paper().set("body.k_v", 1.3).set("arena.patches[1].size", 2)
    assert loaded == made and loaded != unstuck.Scenario.paper()
    assert made.to_toml() == path.read_text()
    assert unstuck.Scenario.paper().to_toml() == cli(unstuck_bin, "scenario", "--write", "-")
    for other in (pickle.loads(pickle.dumps(made)), copy.deepcopy(made), made.copy()):
        assert other == made and other.settings == made.settings
    c = made.copy().set("body.k_v", 1.0)
    assert c != made  # copies are independent


@pytest.mark.parametrize("family, seed", [("maze", 7), ("box-canyon", 2), ("rooms", 11)])
def test_scenario_arena_is_unstuck_arena(unstuck_bin, tmp_path, family, seed):
    path = tmp_path / "a.toml"
    cli(unstuck_bin, "arena", "--family", family, "--seed", str(seed), "--write", str(path))
    made = unstuck.Scenario.arena(family, seed=seed)
    # The file is the scenario's TOML under a line saying what wrote it.
    assert path.read_text() == (f"# Written by: unstuck arena --family {family} --seed {seed}\n"
                                + made.to_toml())
    assert made == unstuck.Scenario.load(str(path))
    assert (made.family, made.arena_seed, made.source) == (family, seed, None)
    assert made != unstuck.Scenario.arena(family, seed=seed + 1)
    assert repr(made) == f"Scenario.arena({family!r}, seed={seed})"
    other = pickle.loads(pickle.dumps(made.copy().set("body.k_v", 1.3)))
    assert (other.family, other.arena_seed) == (family, seed)
    assert other == made.copy().set("body.k_v", 1.3) and other != made
    # A trial in it is the CLI's in the file.
    _, mine = unstuck.run("stasis+cyclic", seed=3, trial=1, scenario=made, max_steps=20000,
                          trace=False)
    out = cli(unstuck_bin, "run", "--scenario", str(path), "--condition", "stasis+cyclic",
              "--seed", "3", "--trial", "1", "--max-steps", "20000")
    assert re.search(rf"^steps\s+{mine['steps']}$", out, re.M)
    assert re.search(rf"^end\s+x {mine['end'][0]:.6g}, y {mine['end'][1]:.6g}", out, re.M)


def test_scenario_arena_of_the_paper_family_is_the_paper_scenario():
    assert unstuck.Scenario.arena("paper", seed=9) == unstuck.Scenario.paper()
    assert unstuck.Scenario.arena("paper", seed=9).arena_seed == 0
    assert unstuck.Scenario.paper().family is None
    with pytest.raises(ValueError, match=r"family: unknown arena family 'mazes' \(expected "
                                         r"paper, box-canyon, maze"):
        unstuck.Scenario.arena("mazes")


def test_scenario_load_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("dt = 0.1\n[body]\nk_vv = 2\n")
    with pytest.raises(ValueError, match=r"bad\.toml:3:.*k_vv"):
        unstuck.Scenario.load(str(bad))
    with pytest.raises(FileNotFoundError, match=r"missing\.toml"):
        unstuck.Scenario.load(str(tmp_path / "missing.toml"))


@pytest.mark.parametrize(
    "key, value, message",
    [("detectors.gate.nope", 1, r"detectors\.gate\.nope: unknown key"),
     ("detectors.gate.tau_sigma", -1.0, r"detectors\.gate\.tau_sigma: expected a value in"),
     ("detectors.stasis.k1", "abc[", r"detectors\.stasis\.k1: expected a TOML value"),
     ("arena.patches[9].size", 1, r"arena\.patches\[9\]: no such item"),
     ("body", 1, r"body"),
     ("dt", float("nan"), r"^dt: expected a finite number"),
     ("detectors.stasis.k1", [1, 2], r"detectors\.stasis\.k1")])
def test_set_errors_name_the_key_and_leave_the_scenario(unstuck_bin, tmp_path, key, value,
                                                         message):
    s = unstuck.Scenario.paper()
    with pytest.raises(ValueError, match=message):
        s.set(key, value)
    assert s == unstuck.Scenario.paper() and s.settings == []
    if isinstance(value, (int, str)) and not isinstance(value, bool):
        # The CLI refuses the same setting, naming the same key.
        p = subprocess.run([str(unstuck_bin), "scenario", "--write", str(tmp_path / "x.toml"),
                            "--set", f"{key}={value}"], capture_output=True, text=True)
        assert p.returncode == 2 and key.split("[")[0] in p.stderr


def test_set_refuses_other_types():
    with pytest.raises(TypeError, match=r"^detectors\.stasis\.k1: expected a str"):
        unstuck.Scenario.paper().set("detectors.stasis.k1", {"a": 1})


def test_reproduce_releases_the_gil():
    ticks = 0
    done = threading.Event()

    def work():
        unstuck.reproduce(conditions=["stasis+cyclic"], seed=4, trials=96, max_steps=1_000_000,
                          threads=1, lanes=1)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    assert elapsed > 0.05, elapsed  # long enough to see the main thread run alongside it
    assert ticks > 10, (ticks, elapsed)


@pytest.mark.parametrize(
    "call, message",
    [(lambda: unstuck.run("lazy"), r"^condition: unknown condition 'lazy'"),
     (lambda: unstuck.run("stasis", starts="same"), r"^starts: unknown start mode 'same'"),
     (lambda: unstuck.run("stasis", trial=-1), r"^trial: expected a value >= 0, got -1$"),
     (lambda: unstuck.run("stasis", max_steps=0), r"^max_steps: expected a value in \[1, 10\^12\]"),
     (lambda: unstuck.reproduce(conditions=["stasis", "x"]),
      r"^conditions: unknown condition 'x'"),
     (lambda: unstuck.reproduce(trials=0), r"trials")],
)
def test_bad_arguments_are_value_errors_naming_them(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_runs_keep_every_seed_exactly(tmp_path):
    # Fixed dtypes whatever the values: seeds uint64, so that concat of two results (one with
    # only seeds below 2**63, one with seeds above) stays uint64, a Parquet file keeps them, and
    # the largest seed still replays its trial.
    pandas = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    big = unstuck.reproduce(conditions=["stasis"], seed=2**64 - 1, trials=6, max_steps=3000)
    small = unstuck.reproduce(conditions=["stasis"], seed=1, trials=2, max_steps=3000)
    for r in (big, small):
        dtypes = {c: str(t) for c, t in r.runs.dtypes.items()}
        assert {c: dtypes[c] for c in unstuck.simulation.RUN_DTYPES} == \
            unstuck.simulation.RUN_DTYPES
    assert (small.runs.seed < 2**63).all()  # on its own pandas would have made this int64
    assert (big.runs.seed >= 2**63).any()
    both = pandas.concat([small.runs, big.runs], ignore_index=True)
    assert both.seed.dtype == "uint64" and both.start_seed.dtype == "uint64"
    path = tmp_path / "runs.parquet"
    both.to_parquet(path)
    back = pandas.read_parquet(path)
    pandas.testing.assert_frame_equal(back, both)
    row = back.iloc[int(back.seed.values.argmax())]
    expected = max(run["seed"] for run in big["conditions"][0]["runs"])
    assert int(row.seed) == expected
    _, summary = unstuck.run("stasis", seed=2**64 - 1, trial=int(row.trial), max_steps=3000,
                             trace=False)
    assert summary["seed"] == int(row.seed) and summary["steps"] == int(row.steps)
    assert summary["start_seed"] == int(row.start_seed)
