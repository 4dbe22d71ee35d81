"""How often a condition's gate is open, from its trials' traces (a tool of this repository, not
part of the installed package; docs/benchmark.md, "Tuned on the task families"):

  python tools/gate_share.py --unstuck PATH --arenas DIR --condition NAME [--settings FILE]
      [--trials N] [--seed S] [--max-steps M]

Runs trials 0 .. N-1 of CONDITION (shared starts, benchmark seed S) on every scenario file in DIR
(a benchmark's arenas/ directory) with `unstuck run --trace -`, at the defaults and, with
--settings, at the condition's settings in that tuned-settings file, and prints a Markdown table:
per setting the trials, the median steps (to find all food, or the step limit) and the mean
over trials of the share of steps whose gate is open (above 5 % of the setting's w_max, the
replay's "gated injection" colour's threshold). Python 3.11 or later (tomllib). Bad arguments
exit 2 naming them.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import pathlib
import statistics
import subprocess
import sys

W_MAX_KEY = "detectors.gate.w_max"
OPEN = 0.05  # of w_max: the gate counts as open above it


def scenario_w_max(scenario) -> float:
    """The scenario file's detectors.gate.w_max (tomllib: Python 3.11 or later)."""
    import tomllib
    with open(scenario, "rb") as f:
        return float(tomllib.load(f)["detectors"]["gate"]["w_max"])


def trial_gate(unstuck, scenario, condition, trial, seed, max_steps, settings, w_max):
    """(steps, share of steps with the gate open) of one trial, from its trace."""
    flags = [a for k, v in settings.items() for a in ("--set", f"{k}={v}")]
    out = subprocess.run([unstuck, "run", "--scenario", str(scenario), "--condition", condition,
                          "--seed", str(seed), "--trial", str(trial), "--starts", "shared",
                          "--max-steps", str(max_steps), *flags, "--trace", "-"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"gate_share.py: unstuck run failed: {out.stderr.strip()}")
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    opened = sum(float(r["gate"]) > OPEN * w_max for r in rows)
    return int(rows[-1]["step"]), opened / len(rows)


def table(unstuck, arenas, condition, settings_by_name, trials, seed, max_steps):
    """The Markdown table's lines, one row per setting."""
    lines = ["| setting | trials | median steps | gate open: mean share of steps |",
             "| --- | ---: | ---: | ---: |"]
    for name, settings in settings_by_name.items():
        steps, shares = [], []
        for scenario in arenas:
            w_max = float(settings.get(W_MAX_KEY, scenario_w_max(scenario)))
            for t in range(trials):
                s, share = trial_gate(unstuck, scenario, condition, t, seed, max_steps, settings,
                                      w_max)
                steps.append(s)
                shares.append(share)
        lines.append(f"| {name} | {len(steps)} | {statistics.median(steps):,.0f} | "
                     f"{statistics.mean(shares):.3f} |")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="gate_share.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--unstuck", required=True, help="the unstuck CLI")
    p.add_argument("--arenas", required=True, help="a directory of scenario files")
    p.add_argument("--condition", required=True)
    p.add_argument("--settings", help="a tuned-settings file (docs/benchmark.md)")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-steps", type=int, default=200_000)
    a = p.parse_args(argv)
    if a.trials < 1:
        p.error(f"--trials: expected at least 1, got {a.trials}")
    arenas = sorted(pathlib.Path(a.arenas).glob("*.toml"))
    if not arenas:
        p.error(f"--arenas: no scenario files (*.toml) in {a.arenas}")
    settings_by_name = {"defaults": {}}
    if a.settings:
        try:
            doc = json.loads(pathlib.Path(a.settings).read_text())
            settings_by_name["tuned"] = doc["conditions"][a.condition]
        except (OSError, ValueError, KeyError, TypeError) as e:
            p.error(f"--settings: {a.settings}: expected a tuned-settings file with "
                    f"conditions.{a.condition} ({e})")
    print("\n".join(table(a.unstuck, arenas, a.condition, settings_by_name, a.trials, a.seed,
                          a.max_steps)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
