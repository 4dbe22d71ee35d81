#!/usr/bin/env python3
"""Checks the calibration targets of docs/calibration.md over several experiment seeds.

Runs `unstuck reproduce` (defaults: 100 trials, 10^6 steps) once per seed and prints, per seed,
each condition's found-all count and mean, then which targets hold:

  reactive finds all in 0 of 100; random, stasis+noise, stasis+cyclic in >= 97; stasis in
  75..97 with cycle failures only; mean steps stasis+cyclic < stasis+noise < random; each mean
  within a factor 1.5 of the paper's; random vs stasis+cyclic significant (Welch, p < 0.05).
  The paper's means are those of the condition table (`unstuck conditions --json`), which
  results.json also carries.

  scripts/check_calibration.py --seeds 1-10 [--scenario FILE] [--starts shared]
                               [--unstuck build/unstuck]

Exit status 0 if every target holds for every seed, 1 otherwise.
"""
import argparse, json, os, subprocess, sys, tempfile


def paper_rows(unstuck):
    """The paper's row of every condition that has one, in the table's order, from `unstuck
    conditions --json`: {name: {"found_all", "mean_steps", "sd_steps", "trials", "note"}}."""
    out = subprocess.run([unstuck, "conditions", "--json"], check=True, capture_output=True,
                         text=True).stdout
    return {c["name"]: c["paper"] for c in json.loads(out)["conditions"] if c["paper"] is not None}


def paper_means(rows):
    """{name: the paper's mean steps} of the rows that give one. `rows` maps names to paper rows,
    as paper_rows() returns them or results.json's conditions carry them."""
    return {k: v["mean_steps"] for k, v in rows.items()
            if v is not None and v["mean_steps"] is not None}


def results_paper_means(res):
    """paper_means() of the paper rows a results.json carries."""
    return paper_means({c["name"]: c["paper"] for c in res["conditions"]})


def seeds(text):
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def targets(found, means, stasis_failures, p_random_sc, paper):
    """The targets missed by one table: found[name] and means[name] (None if none found all)
    per condition, the set of the stasis trials' failure classes, Welch's p for random vs
    stasis+cyclic (None to skip that test), and the paper's mean of each condition that has one
    (paper_means())."""
    fails = []
    if "reactive" in found and found["reactive"] != 0:
        fails.append(f"reactive {found['reactive']}/100")
    for name in ("random", "stasis+noise", "stasis+cyclic"):
        if found[name] < 97:
            fails.append(f"{name} {found[name]}/100")
    if not 75 <= found["stasis"] <= 97:
        fails.append(f"stasis {found['stasis']}/100")
    if stasis_failures - {"cycle"}:
        fails.append(f"stasis failures {sorted(stasis_failures)}")
    m = means
    if None in m.values() or not (m["stasis+cyclic"] < m["stasis+noise"] < m["random"]):
        fails.append("order s+c < s+n < random")
    for k, mean in paper.items():
        if m[k] is None or not mean / 1.5 <= m[k] <= mean * 1.5:
            fails.append(f"{k} mean {'-' if m[k] is None else round(m[k])}")
    if p_random_sc is not None and not p_random_sc < 0.05:
        fails.append("random vs s+c not significant")
    return fails


def check(res):
    c = {x["name"]: x for x in res["conditions"]}
    st = c["stasis"]
    p = [x["p"] for x in res["comparisons"] if {x["a"], x["b"]} == {"random", "stasis+cyclic"}]
    paper = results_paper_means(res)
    fails = targets({k: v["found_all"] for k, v in c.items()},
                    {k: c[k]["mean_steps"] for k in paper},
                    {r["failure"] for r in st["runs"] if not r["found_all"]},
                    p[0] if p and p[0] is not None else 1.0,  # null: too few found all
                    paper)
    return c, fails


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--unstuck", default="build/unstuck")
    ap.add_argument("--scenario")
    ap.add_argument("--max-steps", type=int, default=1000000)
    ap.add_argument("--starts", choices=["independent", "shared"], default="independent",
                    help="unstuck reproduce --starts (default: independent, as the tables)")
    args = ap.parse_args()
    passed = checked = 0
    names = list(paper_rows(args.unstuck))  # the conditions the paper ran
    print("seed  " + "  ".join(f"{n:>18}" for n in names) + "  targets")
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds(args.seeds):
            cmd = [args.unstuck, "reproduce", "--seed", str(seed), "--out", tmp,
                   "--max-steps", str(args.max_steps), "--starts", args.starts,
                   "--conditions", ",".join(names)]
            if args.scenario:
                cmd += ["--scenario", args.scenario]
            subprocess.run(cmd, check=True, capture_output=True)
            with open(os.path.join(tmp, "results.json")) as f:
                c, fails = check(json.load(f))
            cells = []
            for n in names:
                mean = c[n]["mean_steps"]
                cells.append(f"{c[n]['found_all']:>3} {'-' if mean is None else round(mean):>14}")
            print(f"{seed:>4}  " + "  ".join(cells) + "  " + ("ok" if not fails else "; ".join(fails)),
                  flush=True)
            passed += not fails
            checked += 1
    print(f"every target holds on {passed} of {checked} seeds")
    return 0 if passed == checked else 1


if __name__ == "__main__":
    sys.exit(main())
