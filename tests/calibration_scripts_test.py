#!/usr/bin/env python3
"""Tests of the calibration scripts (scripts/check_calibration.py, scripts/pool_pass_rate.py,
scripts/sweep.py), on which docs/calibration.md's pass rates and sensitivity table rest.

  python3 tests/calibration_scripts_test.py --unstuck build/unstuck
"""
import argparse, json, os, subprocess, sys, tempfile, tomllib, unittest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import check_calibration  # noqa: E402
import pool_pass_rate  # noqa: E402
import sweep  # noqa: E402

UNSTUCK = "build/unstuck"
PAPER = None  # the paper's means, read from the binary's condition table by setUpModule


def setUpModule():
    global PAPER
    PAPER = check_calibration.paper_means(check_calibration.paper_rows(UNSTUCK))


def table(**over):
    """A table meeting every target, with `over` replacing found or mean entries."""
    found = {"reactive": 0, "random": 100, "stasis": 90, "stasis+noise": 100, "stasis+cyclic": 100}
    means = {"random": 28000.0, "stasis": 14000.0, "stasis+noise": 17000.0, "stasis+cyclic": 13000.0}
    for k, v in over.items():
        name, _, what = k.rpartition("_")
        name = name.replace("sn", "stasis+noise").replace("sc", "stasis+cyclic")
        (found if what == "found" else means)[name] = v
    return found, means


class Targets(unittest.TestCase):
    def misses(self, classes={"cycle"}, p=1e-9, **over):
        found, means = table(**over)
        return check_calibration.targets(found, means, classes, p, PAPER)

    def test_a_table_like_the_papers_meets_every_target(self):
        self.assertEqual(self.misses(), [])

    def test_the_paper_means_come_from_the_condition_table(self):
        # `unstuck conditions --json` and results.json carry the same rows (the values are
        # pinned by tests/conditions_test.cpp).
        self.assertEqual(list(PAPER), ["random", "stasis", "stasis+noise", "stasis+cyclic"])
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([UNSTUCK, "reproduce", "--trials", "2", "--max-steps", "50",
                            "--out", tmp], check=True, capture_output=True)
            with open(os.path.join(tmp, "results.json")) as f:
                self.assertEqual(check_calibration.results_paper_means(json.load(f)), PAPER)

    def test_each_target_is_checked(self):
        self.assertEqual(self.misses(reactive_found=1), ["reactive 1/100"])
        self.assertEqual(self.misses(sn_found=96), ["stasis+noise 96/100"])
        self.assertEqual(self.misses(stasis_found=98), ["stasis 98/100"])
        self.assertEqual(self.misses(stasis_found=74), ["stasis 74/100"])
        self.assertEqual(self.misses(classes={"cycle", "other"}), ["stasis failures ['cycle', 'other']"])
        self.assertEqual(self.misses(p=0.06), ["random vs s+c not significant"])

    def test_order_and_bounds(self):
        # stasis+noise level with stasis+cyclic: the order fails, the bounds hold.
        self.assertEqual(self.misses(sn_mean=13000.0), ["order s+c < s+n < random"])
        # Under 18,505 / 1.5 = 12,336.7: also the lower bound.
        self.assertEqual(self.misses(sn_mean=12300.0, sc_mean=12000.0), ["stasis+noise mean 12300"])
        self.assertEqual(self.misses(sn_mean=12340.0, sc_mean=12000.0), [])
        self.assertEqual(self.misses(sc_mean=10291.0), ["stasis+cyclic mean 10291"])
        # Slower than random and over 1.5 x the paper's.
        self.assertEqual(self.misses(sn_mean=29000.0),
                         ["order s+c < s+n < random", "stasis+noise mean 29000"])

    def test_no_trial_found_all_is_a_miss_not_a_crash(self):
        self.assertIn("stasis+cyclic mean -", self.misses(sc_found=0, sc_mean=None))

    def test_pool_labels_drop_the_figures(self):
        self.assertEqual([pool_pass_rate.label(f) for f in self.misses(sn_mean=29000.0, stasis_found=98)],
                         ["stasis found all", "order", "stasis+noise mean"])


class PoolAgainstCheck(unittest.TestCase):
    """A pool of 100 trials at seed S is the table `unstuck reproduce --seed S` gives, so the pool
    script's verdict on it must be check_calibration's."""

    def test_one_table_gets_the_same_verdict(self):
        with tempfile.TemporaryDirectory() as tmp:
            # At 5,000 steps many trials are cut off, and the stasis agent's are not all cycles.
            for seed, max_steps in ((3, 100000), (24, 5000)):
                out = os.path.join(tmp, str(seed))
                cmd = [sys.executable, os.path.join(ROOT, "scripts", "pool_pass_rate.py"),
                       "--unstuck", UNSTUCK, "--trials", "100", "--seed", str(seed), "--reactive",
                       "--max-steps", str(max_steps), "--resamples", "50", "--out", out]
                printed = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
                with open(os.path.join(out, "results.json")) as f:
                    res = json.load(f)
                _, fails = check_calibration.check(res)
                t = pool_pass_rate.Table(check_calibration.results_paper_means(res))
                for c in res["conditions"]:
                    for r in c["runs"]:
                        t.add(c["name"], r)
                self.assertEqual(t.fails(), fails)
                if max_steps == 5000:
                    self.assertIn("stasis failures", t.misses())
                holds = "every target holds on " + ("1" if not fails else "0") + " of 1"
                self.assertIn(holds, printed)

    def test_a_kept_run_of_other_settings_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            base = [sys.executable, os.path.join(ROOT, "scripts", "pool_pass_rate.py"),
                    "--unstuck", UNSTUCK, "--trials", "100", "--max-steps", "2000",
                    "--resamples", "10", "--out", tmp]
            subprocess.run(base + ["--seed", "5"], check=True, capture_output=True)
            r = subprocess.run(base + ["--seed", "6"], capture_output=True, text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("expected seed 6", r.stderr)
            r = subprocess.run(base[:-2] + ["--trials", "150"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("--trials", r.stderr)


class Sweep(unittest.TestCase):
    """sweep.py runs its variants through `unstuck --set`, its neuron and synapse shorthands
    resolved to the items of the scenario's lists."""

    SWEEP = os.path.join(ROOT, "scripts", "sweep.py")
    VARIANT = "neuron.LSI.time_constant=3+synapse.LMI>RM.weight=0+body.k_theta=1.3"

    def scenario(self, tmp, name, *sets):
        path = os.path.join(tmp, name)
        subprocess.run([UNSTUCK, "scenario", "--write", path] + [a for s in sets for a in ("--set", s)],
                       check=True, capture_output=True)
        with open(path, "rb") as f:
            return path, tomllib.load(f)

    def test_write_gives_the_scenario_with_the_overrides(self):
        with tempfile.TemporaryDirectory() as tmp:
            _, expected = self.scenario(tmp, "base.toml")
            [lsi] = [n for n in expected["network"]["neurons"] if n["name"] == "LSI"]
            lsi["time_constant"] = 3.0
            [syn] = [s for s in expected["network"]["synapses"] if (s["from"], s["to"]) == ("LMI", "RM")]
            syn["weight"] = 0.0
            expected["body"]["k_theta"] = 1.3
            out = os.path.join(tmp, "variant.toml")
            subprocess.run([sys.executable, self.SWEEP, "--unstuck", UNSTUCK, "--write", out, self.VARIANT],
                           check=True, capture_output=True)
            with open(out, "rb") as f:
                self.assertEqual(tomllib.load(f), expected)

    def test_a_variant_is_reproduce_of_the_scenario_with_the_overrides(self):
        with tempfile.TemporaryDirectory() as tmp:
            _, base = self.scenario(tmp, "base.toml")
            names = [n["name"] for n in base["network"]["neurons"]]
            pairs = [(s["from"], s["to"]) for s in base["network"]["synapses"]]
            path, _ = self.scenario(tmp, "variant.toml",
                                    f"network.neurons[{names.index('LSI')}].time_constant=3",
                                    f"network.synapses[{pairs.index(('LMI', 'RM'))}].weight=0",
                                    "body.k_theta=1.3")
            run = ["--trials", "3", "--seed", "4", "--max-steps", "20000", "--conditions", "stasis,stasis+cyclic"]
            printed = subprocess.run([sys.executable, self.SWEEP, "--unstuck", UNSTUCK, self.VARIANT] + run,
                                     check=True, capture_output=True, text=True).stdout.splitlines()
            lines = {}
            for name, scenario in (("baseline", []), (self.VARIANT, ["--scenario", path])):
                out = os.path.join(tmp, "out-" + str(len(lines)))
                subprocess.run([UNSTUCK, "reproduce", "--out", out] + run + scenario, check=True, capture_output=True)
                with open(os.path.join(out, "results.json")) as f:
                    lines[name] = f"{name}: " + " | ".join(map(sweep.cell, json.load(f)["conditions"]))
            self.assertEqual(printed, [lines["baseline"], lines[self.VARIANT]])
            self.assertNotEqual(printed[0].split(": ")[1], printed[1].split(": ")[1])

    def test_a_bad_override_is_refused_naming_it(self):
        for variant, needle in (("body.wingspan=2", "--set body.wingspan=2: body.wingspan: unknown key"),
                                ("neuron.XX.bias=1", "no neuron named XX"),
                                ("synapse.LM>XX.weight=1", "no synapse from LM to XX"),
                                ("body.k_v=fast", "body.k_v: expected a number")):
            with tempfile.TemporaryDirectory() as tmp:
                r = subprocess.run([sys.executable, self.SWEEP, "--unstuck", UNSTUCK, "--write",
                                    os.path.join(tmp, "v.toml"), variant], capture_output=True, text=True)
                self.assertNotEqual(r.returncode, 0)
                self.assertIn(needle, r.stderr)
                self.assertFalse(os.path.exists(os.path.join(tmp, "v.toml")))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--unstuck", default=UNSTUCK)
    args, rest = ap.parse_known_args()
    UNSTUCK = os.path.abspath(args.unstuck)
    unittest.main(argv=[sys.argv[0]] + rest)
