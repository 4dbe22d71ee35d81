"""python tools/calibration.py (docs/calibration.md's pass rates and one-at-a-time variants):
the targets, the pool's verdict against the seed check's, and the variants against `unstuck
reproduce --set` and `unstuck scenario --write`."""

from __future__ import annotations

import json
import subprocess
import sys

try:
    import tomllib
except ModuleNotFoundError:
    import tomli as tomllib

import importlib.util

import pytest

import unstuck

from conftest import REPO

# tools/calibration.py is a tool of the repository, not a module of the installed package.
TOOL = REPO / "tools" / "calibration.py"
_spec = importlib.util.spec_from_file_location("calibration", TOOL)
cal = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cal)


def table(**over):
    """A table meeting every target, with `over` replacing found or mean entries."""
    found = {"reactive": 0, "random": 100, "stasis": 90, "stasis+noise": 100, "stasis+cyclic": 100}
    means = {"random": 28000.0, "stasis": 14000.0, "stasis+noise": 17000.0,
             "stasis+cyclic": 13000.0}
    for k, v in over.items():
        name, _, what = k.rpartition("_")
        name = name.replace("sn", "stasis+noise").replace("sc", "stasis+cyclic")
        (found if what == "found" else means)[name] = v
    return found, means


@pytest.fixture(scope="module")
def paper():
    return cal.paper_means(cal.paper_rows())


def misses(paper, classes={"cycle"}, p=1e-9, **over):
    found, means = table(**over)
    return cal.targets(found, means, classes, p, paper)


def calibration(*args, timeout=600):
    return subprocess.run([sys.executable, str(TOOL), *args],
                          capture_output=True, text=True, timeout=timeout)


def test_a_table_like_the_papers_meets_every_target(paper):
    assert misses(paper) == []


def test_the_paper_means_come_from_the_condition_table(unstuck_bin, paper):
    assert list(paper) == ["random", "stasis", "stasis+noise", "stasis+cyclic"]
    theirs = json.loads(subprocess.run([str(unstuck_bin), "conditions", "--json"], check=True,
                                       capture_output=True, text=True).stdout)
    assert unstuck.conditions() == theirs["conditions"]
    res = unstuck.reproduce(trials=2, max_steps=50)
    assert cal.results_paper_means(res) == paper


def test_each_target_is_checked(paper):
    assert misses(paper, reactive_found=1) == ["reactive 1/100"]
    assert misses(paper, sn_found=96) == ["stasis+noise 96/100"]
    assert misses(paper, stasis_found=98) == ["stasis 98/100"]
    assert misses(paper, stasis_found=74) == ["stasis 74/100"]
    assert misses(paper, classes={"cycle", "other"}) == ["stasis failures ['cycle', 'other']"]
    assert misses(paper, p=0.06) == ["random vs s+c not significant"]


def test_order_and_bounds(paper):
    # stasis+noise level with stasis+cyclic: the order fails, the bounds hold.
    assert misses(paper, sn_mean=13000.0) == ["order s+c < s+n < random"]
    # Under 18,505 / 1.5 = 12,336.7: also the lower bound.
    assert misses(paper, sn_mean=12300.0, sc_mean=12000.0) == ["stasis+noise mean 12300"]
    assert misses(paper, sn_mean=12340.0, sc_mean=12000.0) == []
    assert misses(paper, sc_mean=10291.0) == ["stasis+cyclic mean 10291"]
    # Slower than random and over 1.5 x the paper's.
    assert misses(paper, sn_mean=29000.0) == ["order s+c < s+n < random",
                                              "stasis+noise mean 29000"]


def test_no_trial_found_all_is_a_miss_not_a_crash(paper):
    assert "stasis+cyclic mean -" in misses(paper, sc_found=0, sc_mean=None)


def test_pool_labels_drop_the_figures(paper):
    assert [cal.label(f) for f in misses(paper, sn_mean=29000.0, stasis_found=98)] == \
        ["stasis found all", "order", "stasis+noise mean"]


@pytest.mark.parametrize("seed, max_steps", [(3, 100000), (24, 5000)])
def test_a_pool_of_one_table_gets_the_seed_checks_verdict(tmp_path, seed, max_steps):
    # A pool of 100 trials at seed S is the table of `reproduce --seed S`. At 5,000 steps many
    # trials are cut off, and the stasis agent's are not all cycles.
    out = tmp_path / "pool"
    p = calibration("pool", "--trials", "100", "--seed", str(seed), "--reactive",
                    "--max-steps", str(max_steps), "--resamples", "50", "--out", str(out))
    assert p.returncode == 0, p.stderr
    res = json.loads((out / "results.json").read_text())
    _, fails = cal.check_results(res)
    t = cal.Table(cal.results_paper_means(res))
    for c in res["conditions"]:
        for r in c["runs"]:
            t.add(c["name"], r)
    assert t.fails() == fails
    if max_steps == 5000:
        assert "stasis failures" in t.misses()
    assert "every target holds on " + ("1" if not fails else "0") + " of 1" in p.stdout


def test_a_kept_pool_of_other_settings_is_refused(tmp_path):
    base = ["pool", "--trials", "100", "--max-steps", "2000", "--resamples", "10",
            "--out", str(tmp_path)]
    assert calibration(*base, "--seed", "5").returncode == 0
    p = calibration(*base, "--seed", "6")
    assert p.returncode == 1 and "expected seed 6" in p.stderr
    p = calibration(*base[:1], "--trials", "150")
    assert p.returncode == 2 and "--trials" in p.stderr


def test_check_prints_each_seed_and_the_tally(unstuck_bin, tmp_path):
    p = calibration("check", "--seeds", "2", "--max-steps", "20000")
    lines = p.stdout.splitlines()
    assert lines[0].split()[0] == "seed" and lines[-1].endswith("of 1 seeds")
    subprocess.run([str(unstuck_bin), "reproduce", "--seed", "2", "--max-steps", "20000",
                    "--conditions", "random,stasis,stasis+noise,stasis+cyclic",
                    "--out", str(tmp_path / "r")], check=True, capture_output=True, timeout=600)
    _, fails = cal.check_results(json.loads((tmp_path / "r/results.json").read_text()))
    assert lines[1].endswith("ok" if not fails else "; ".join(fails))
    assert p.returncode == (0 if not fails else 1)


VARIANT = "neuron.LSI.time_constant=3+synapse.LMI>RM.weight=0+body.k_theta=1.3"


def test_write_gives_the_scenario_with_the_overrides(unstuck_bin, tmp_path):
    expected = tomllib.loads(unstuck.Scenario.paper().to_toml())
    [lsi] = [n for n in expected["network"]["neurons"] if n["name"] == "LSI"]
    lsi["time_constant"] = 3.0
    [syn] = [s for s in expected["network"]["synapses"] if (s["from"], s["to"]) == ("LMI", "RM")]
    syn["weight"] = 0.0
    expected["body"]["k_theta"] = 1.3
    out = tmp_path / "variant.toml"
    p = calibration("variants", "--write", str(out), VARIANT)
    assert p.returncode == 0, p.stderr
    assert tomllib.loads(out.read_text()) == expected
    names = [n["name"] for n in expected["network"]["neurons"]]
    pairs = [(s["from"], s["to"]) for s in expected["network"]["synapses"]]
    theirs = subprocess.run(
        [str(unstuck_bin), "scenario", "--write", "-",
         "--set", f"network.neurons[{names.index('LSI')}].time_constant=3",
         "--set", f"network.synapses[{pairs.index(('LMI', 'RM'))}].weight=0",
         "--set", "body.k_theta=1.3"], check=True, capture_output=True, text=True).stdout
    assert out.read_text() == theirs


def test_a_variant_is_reproduce_of_the_scenario_with_the_overrides(unstuck_bin, tmp_path):
    path = tmp_path / "variant.toml"
    assert calibration("variants", "--write", str(path), VARIANT).returncode == 0
    run = ["--trials", "3", "--seed", "4", "--max-steps", "20000",
           "--conditions", "stasis,stasis+cyclic"]
    p = calibration("variants", VARIANT, *run)
    assert p.returncode == 0, p.stderr
    printed = p.stdout.splitlines()
    lines = []
    for name, scenario in (("baseline", []), (VARIANT, ["--scenario", str(path)])):
        out = tmp_path / f"out-{len(lines)}"
        subprocess.run([str(unstuck_bin), "reproduce", "--out", str(out), *run, *scenario],
                       check=True, capture_output=True, timeout=600)
        doc = json.loads((out / "results.json").read_text())
        lines.append(f"{name}: " + " | ".join(map(cal.cell, doc["conditions"])))
    assert printed == lines
    assert printed[0].split(": ")[1] != printed[1].split(": ")[1]


@pytest.mark.parametrize("variant, needle",
                         [("body.wingspan=2", "body.wingspan: unknown key"),
                          ("neuron.XX.bias=1", "no neuron named XX"),
                          ("synapse.LM>XX.weight=1", "no synapse from LM to XX"),
                          ("body.k_v=fast", "body.k_v: expected a number")])
def test_a_bad_override_is_refused_naming_it(tmp_path, variant, needle):
    p = calibration("variants", "--write", str(tmp_path / "v.toml"), variant)
    assert p.returncode == 2 and needle in p.stderr, p.stderr
    assert not (tmp_path / "v.toml").exists()


def test_welch_is_the_cores_test_of_results_json():
    # The pool's Welch p from counts and sums is the p results.json's comparisons report (the
    # core's test: Student's t at the Welch-Satterthwaite df, not a normal approximation).
    res = unstuck.reproduce(conditions=["random", "stasis+cyclic"], seed=2, trials=12,
                            max_steps=200_000)
    steps = {c["name"]: [float(r["steps"]) for r in c["runs"] if r["found_all"]]
             for c in res["conditions"]}
    a, b = steps["random"], steps["stasis+cyclic"]
    assert len(a) >= 2 and len(b) >= 2
    p = cal.welch_p(len(a), sum(a), sum(x * x for x in a), len(b), sum(b), sum(x * x for x in b))
    (reported,) = [c["p"] for c in res["comparisons"]
                   if {c["a"], c["b"]} == {"random", "stasis+cyclic"}]
    assert p == pytest.approx(reported, rel=1e-9)
    assert cal.welch_p(1, 5.0, 25.0, 3, 3.0, 5.0) == 1.0  # too few: no test


def test_the_tools_are_not_in_the_installed_package():
    import importlib.util as util
    for name in ("unstuck.calibration", "unstuck.reference"):
        assert util.find_spec(name) is None, name
