#!/usr/bin/env python3
"""Fair tuning of the escape strategies against the paper's stasis+cyclic (docs/strategies.md).

Every strategy, stasis+cyclic included, gets the same budget: the same number of constant
settings (setting 0 its defaults, the others drawn by one seeded random search, the same uniform
numbers for every strategy mapped into its documented ranges), each run on the same training
arenas (arena seeds 1..k of each family) with the same trials. A strategy's chosen setting is
its best on training (found-all rate, then mean steps of the trials that found all); it is
then reported on held-out arenas (other seeds, and the paper arena), beside its defaults.

Only `unstuck` is run (reproduce, arena): every figure here can be re-run row by row.

  python3 scripts/tune_strategies.py --unstuck build/unstuck --out results-strategies
"""
import argparse
import json
import math
import random
import subprocess
import sys
from pathlib import Path

CONDITIONS = ["stasis+cyclic", "progress+recovery", "reward-timeout", "levy", "avoid-past"]

# The constants each condition's search varies, with their ranges (uniform), and the scenario
# keys. Defaults are the scenario's (include/unstuck/forager.hpp, detectors.hpp).
SEARCH = {
    "stasis+cyclic": [
        ("detectors.gate.w_max", 4.0, 12.0),
        ("detectors.gate.tau_sigma", 0.2, 0.6),
        ("detectors.stasis.tau_s", None, None),  # filled below from the defaults' scale
    ],
    "progress+recovery": [
        ("strategies.progress-recovery.radius", 2.5, 10.0),
        ("strategies.progress-recovery.time", 3.0, 20.0),
        ("strategies.progress-recovery.spin_angle", 0.8, 3.14),
    ],
    "reward-timeout": [
        ("strategies.reward-timeout.time", 5.0, 40.0),
        ("strategies.reward-timeout.duration", 3.0, 20.0),
        ("strategies.reward-timeout.weight", 4.0, 12.0),
    ],
    "levy": [
        ("strategies.levy.time", 2.0, 20.0),
        ("strategies.levy.mu", 1.5, 3.0),
        ("strategies.levy.min_length", 1.0, 8.0),
    ],
    "avoid-past": [
        ("strategies.avoid-past.cell", 3.0, 10.0),
        ("strategies.avoid-past.gain", 0.02, 0.5),
        ("strategies.avoid-past.max_current", 0.1, 0.6),
    ],
}


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def settings(count, seed):
    """Setting 0: the defaults ({}); settings 1..count-1: one draw of uniforms per constant slot,
    the same numbers for every condition."""
    rng = random.Random(seed)
    draws = [[rng.random() for _ in range(3)] for _ in range(count - 1)]
    out = {c: [{}] for c in CONDITIONS}
    for c in CONDITIONS:
        for u in draws:
            s = {}
            for (key, lo, hi), x in zip(SEARCH[c], u):
                s[key] = lo + x * (hi - lo)
            out[c].append(s)
    return out


def arena_file(unstuck, family, seed, where):
    if family == "paper":
        return None
    path = where / f"{family}-{seed}.toml"
    if not path.exists():
        run([unstuck, "arena", "--family", family, "--seed", str(seed), "--write", str(path)])
    return path


def reproduce(unstuck, arena, conditions, sets, trials, max_steps, seed, out, threads):
    cmd = [unstuck, "reproduce", "--trials", str(trials), "--max-steps", str(max_steps),
           "--seed", str(seed), "--starts", "shared", "--threads", str(threads),
           "--conditions", ",".join(conditions), "--out", str(out)]
    if arena is not None:
        cmd += ["--scenario", str(arena)]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v:.6g}"]
    run(cmd)
    doc = json.loads((out / "results.json").read_text())
    res = {}
    for c in doc["conditions"]:
        runs = c["runs"]
        found = [r for r in runs if r["found_all"]]
        res[c["name"]] = {
            "trials": len(runs),
            "found_all": len(found),
            "steps_found": [r["steps"] for r in found],
            "patches_eaten": [r["patches_eaten"] for r in runs],
            "failures": [r["failure"] for r in runs if not r["found_all"]],
        }
    return res, cmd


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--unstuck", default="build/unstuck")
    ap.add_argument("--out", default="results-strategies")
    ap.add_argument("--families", default="box-canyon,maze,rooms,clutter")
    ap.add_argument("--train-seeds", default="1,2")
    ap.add_argument("--test-seeds", default="101,102,103")
    ap.add_argument("--settings", type=int, default=8)
    ap.add_argument("--search-seed", type=int, default=15)
    ap.add_argument("--trials", type=int, default=10, help="trials per arena when training")
    ap.add_argument("--test-trials", type=int, default=20, help="trials per arena when testing")
    ap.add_argument("--max-steps", type=int, default=40000)
    ap.add_argument("--seed", type=int, default=1, help="the experiment seed of every run")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    out = Path(a.out)
    (out / "arenas").mkdir(parents=True, exist_ok=True)
    families = a.families.split(",")
    train = [(f, int(s)) for f in families for s in a.train_seeds.split(",")]
    test = [("paper", 0)] + [(f, int(s)) for f in families for s in a.test_seeds.split(",")]
    # The stasis threshold's range: half to twice its default.
    tau_s = float(run([a.unstuck, "scenario", "--write", "-"]).stdout.split("tau_s = ")[1]
                  .split()[0])
    SEARCH["stasis+cyclic"][2] = ("detectors.stasis.tau_s", tau_s / 2, tau_s * 2)
    grid = settings(a.settings, a.search_seed)
    log = {"args": vars(a), "search": {c: SEARCH[c] for c in CONDITIONS}, "settings": grid,
           "train": {}, "test": {}, "commands": []}

    # Training: setting i of every condition at once (their constants are separate keys; the
    # detectors' gate feeds stasis+cyclic only), shared starts.
    score = {c: [[0, 0, []] for _ in range(a.settings)] for c in CONDITIONS}
    for i in range(a.settings):
        sets = {}
        for c in CONDITIONS:
            sets.update(grid[c][i])
        for fam, s in train:
            arena = arena_file(a.unstuck, fam, s, out / "arenas")
            res, cmd = reproduce(a.unstuck, arena, CONDITIONS, sets, a.trials, a.max_steps,
                                 a.seed, out / "run", a.threads)
            log["commands"].append(cmd)
            for c in CONDITIONS:
                score[c][i][0] += res[c]["found_all"]
                score[c][i][1] += res[c]["trials"]
                score[c][i][2] += res[c]["steps_found"]
            log["train"][f"{i}:{fam}:{s}"] = res
        print(f"setting {i}: " + ", ".join(
            f"{c} {score[c][i][0]}/{score[c][i][1]}" for c in CONDITIONS), flush=True)

    def key(sc):
        mean = sum(sc[2]) / len(sc[2]) if sc[2] else math.inf
        return (-sc[0] / sc[1], mean)

    chosen = {c: min(range(a.settings), key=lambda i: key(score[c][i])) for c in CONDITIONS}
    log["chosen"] = {c: {"setting": chosen[c], "constants": grid[c][chosen[c]],
                         "train_found_all": score[c][chosen[c]][0],
                         "train_trials": score[c][chosen[c]][1]} for c in CONDITIONS}

    # Held out: the defaults (setting 0) and the chosen setting of every condition.
    table = {}
    for label, pick in (("defaults", {c: 0 for c in CONDITIONS}), ("tuned", chosen)):
        sets = {}
        for c in CONDITIONS:
            sets.update(grid[c][pick[c]])
        for fam, s in test:
            arena = arena_file(a.unstuck, fam, s, out / "arenas")
            res, cmd = reproduce(a.unstuck, arena, CONDITIONS, sets, a.test_trials, a.max_steps,
                                 a.seed, out / "run", a.threads)
            log["commands"].append(cmd)
            log["test"][f"{label}:{fam}:{s}"] = res
            for c in CONDITIONS:
                t = table.setdefault((label, c, fam), [0, 0, [], []])
                t[0] += res[c]["found_all"]
                t[1] += res[c]["trials"]
                t[2] += res[c]["steps_found"]
                t[3] += res[c]["failures"]
    (out / "tuning.json").write_text(json.dumps(log, indent=1))

    print("\nchosen settings (training found all):")
    for c in CONDITIONS:
        ch = log["chosen"][c]
        consts = ", ".join(f"{k.split('.')[-1]} = {v:.3g}" for k, v in ch["constants"].items())
        print(f"  {c}: setting {ch['setting']} ({ch['train_found_all']}/{ch['train_trials']})"
              f" {consts or 'the defaults'}")
    fams = ["paper"] + families + ["held-out generated"]
    for label in ("defaults", "tuned"):
        print(f"\nheld-out arenas, {label}: found all (95 % Wilson interval), mean steps of those "
              "that did; failures stasis/cycle")
        print("| condition | " + " | ".join(fams) + " |")
        print("|---" * (len(fams) + 1) + "|")
        for c in CONDITIONS:
            cells = []
            for fam in fams:
                if fam == "held-out generated":
                    parts = [table[(label, c, f)] for f in families]
                    k = sum(p[0] for p in parts)
                    n = sum(p[1] for p in parts)
                    steps = [x for p in parts for x in p[2]]
                    fails = [x for p in parts for x in p[3]]
                else:
                    k, n, steps, fails = table[(label, c, fam)]
                lo, hi = wilson(k, n)
                mean = f"{sum(steps) / len(steps):,.0f}" if steps else "-"
                st = sum(1 for f in fails if f == "stasis")
                cy = sum(1 for f in fails if f == "cycle")
                cells.append(f"{k}/{n} ({lo:.2f}–{hi:.2f}), {mean}; {st}/{cy}")
            name = c + (" (given position)" if c == "avoid-past" else "")
            print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
