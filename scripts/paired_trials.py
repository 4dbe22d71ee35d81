#!/usr/bin/env python3
"""Sets stasis+noise and stasis+cyclic against the stasis agent, start by start.

Runs `unstuck reproduce --starts shared --conditions stasis,stasis+noise,stasis+cyclic` once per
seed (so trial k of each condition starts from the same pose) and prints, over all the seeds'
trials: each condition's mean steps over the trials that found all food, split by whether the
stasis trial from the same start found all or looped; how many trials took over --long steps
and from which starts; stasis+noise's mean without them; and how those long trials are spread
over the seeds (docs/calibration.md, "Fresh seeds").

  python3 scripts/paired_trials.py --seeds 61-100 [--long 60000] [--unstuck build/unstuck]
"""
import argparse
import collections
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_calibration import seeds  # noqa: E402

CONDITIONS = ["stasis", "stasis+noise", "stasis+cyclic"]


def mean_found(trials):
    steps = [t["steps"] for t in trials if t["found_all"]]
    return f"{statistics.mean(steps) / 1000:.1f}k" if steps else "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="61-100")
    ap.add_argument("--long", type=int, default=60000, help="a long trial: more steps than this")
    ap.add_argument("--unstuck", default="build/unstuck")
    ap.add_argument("--scenario")
    args = ap.parse_args()
    try:
        seed_list = seeds(args.seeds)
    except ValueError:
        ap.error(f"--seeds: expected numbers and ranges like 61-100,7, got {args.seeds!r}")
    rows = []  # (seed, stasis run, stasis+noise run, stasis+cyclic run), one per start
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seed_list:
            cmd = [args.unstuck, "reproduce", "--seed", str(seed), "--out", tmp, "--starts",
                   "shared", "--conditions", ",".join(CONDITIONS)]
            if args.scenario:
                cmd += ["--scenario", args.scenario]
            subprocess.run(cmd, check=True, capture_output=True)
            with open(os.path.join(tmp, "results.json")) as f:
                runs = {c["name"]: c["runs"] for c in json.load(f)["conditions"]}
            rows += [(seed, *(runs[n][k] for n in CONDITIONS))
                     for k in range(len(runs["stasis"]))]

    went = [r for r in rows if r[1]["found_all"]]
    looped = [r for r in rows if not r[1]["found_all"]]
    print(f"{len(rows)} starts over {len(seed_list)} seeds (shared starts); mean steps of the "
          "trials that found all:")
    print(f"  {'':44} {'stasis':>8} {'s+noise':>8} {'s+cyclic':>8}")
    for label, subset in (("all starts", rows),
                          (f"starts where stasis found all ({len(went)})", went),
                          (f"starts where stasis did not ({len(looped)})", looped)):
        print(f"  {label:44} " + " ".join(f"{mean_found([r[i] for r in subset]):>8}"
                                           for i in (1, 2, 3)))
    for i, name in ((2, "stasis+noise"), (3, "stasis+cyclic")):
        steps = [r[i]["steps"] for r in rows if r[i]["found_all"]]
        median_looped = [r[i]["steps"] for r in looped if r[i]["found_all"]]
        long_ones = [r for r in rows if r[i]["found_all"] and r[i]["steps"] > args.long]
        from_went = sum(r[1]["found_all"] for r in long_ones)
        share = sum(r[i]["steps"] for r in long_ones) / sum(steps) if steps else 0.0
        short = [s for s in steps if s <= args.long]
        without = f"{statistics.mean(short) / 1000:.1f}k" if short else "-"
        print(f"{name}: {len(long_ones)} trials found all after more than {args.long:,} steps "
              f"({from_went} from starts where stasis found all), {share:.0%} of its steps; "
              f"mean without them {without}")
        if median_looped:
            print(f"  median steps from the starts where stasis did not find all: "
                  f"{statistics.median(median_looped) / 1000:.1f}k")
        per_seed = collections.Counter(r[0] for r in long_ones)
        spread = collections.Counter(per_seed.get(s, 0) for s in seed_list)
        print("  seeds with 0, 1, 2, ... such trials: " +
              ", ".join(f"{n}: {spread[n]}" for n in sorted(spread)))
    sc_means = []
    for seed in seed_list:
        steps = [r[3]["steps"] for r in rows if r[0] == seed and r[3]["found_all"]]
        if steps:
            sc_means.append(statistics.mean(steps))
    if len(sc_means) > 1:
        print(f"stasis+cyclic's per-seed mean: {statistics.mean(sc_means) / 1000:.1f}k, "
              f"sd {statistics.stdev(sc_means) / 1000:.1f}k over seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
