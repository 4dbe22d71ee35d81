#!/usr/bin/env python3
"""Estimates how often a seed's Table 1 meets every calibration target, from one large run.

check_calibration.py runs 100 trials per condition for each of many seeds. Each seed's table is
a sample of 100 trials per condition, so the share of seeds that meet every target is a property
of the conditions' trial distributions. This script draws those distributions once, with
`unstuck reproduce --trials N` at one seed, and then

  - splits the N trials of each condition into N/100 consecutive tables of 100 (independent,
    like seeds: every trial has its own stream) and counts the tables that meet every target;
  - resamples tables of 100 trials per condition from the pool (bootstrap), which gives a
    smoother estimate of the same share.

The reactive condition is left out unless --reactive is given: it runs every trial to the step
limit, and no detector or gate constant reaches it (its gate is shut). Random vs stasis+cyclic's
Welch test uses the normal approximation to its t distribution (df is near 200 there).

  scripts/pool_pass_rate.py [--trials 10000] [--seed 777] [--scenario FILE] [--reactive]
                            [--max-steps 1000000] [--resamples 4000] [--out DIR]
                            [--unstuck build/unstuck]

With --out DIR the run's results.json is kept there and reused by a later call.
"""
import argparse, json, math, os, random, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_calibration import paper_means, paper_rows, targets  # noqa: E402


def welch_p(a_n, a_sum, a_sq, b_n, b_sum, b_sq):
    """Two-sided p of Welch's t from count, sum and sum of squares (normal approximation)."""
    if a_n < 2 or b_n < 2:
        return 1.0
    ma, mb = a_sum / a_n, b_sum / b_n
    va = (a_sq - a_n * ma * ma) / (a_n - 1)
    vb = (b_sq - b_n * mb * mb) / (b_n - 1)
    se = math.sqrt(va / a_n + vb / b_n)
    return 1.0 if se == 0 else math.erfc(abs(ma - mb) / se / math.sqrt(2))


class Table:
    """One table of 100 trials per condition, accumulated trial by trial; `paper` is the paper's
    mean of each condition that has one (check_calibration.paper_means())."""

    def __init__(self, paper):
        self.paper = paper
        self.n, self.sum, self.sq, self.classes = {}, {}, {}, set()

    def add(self, cond, run):
        n = self.n.setdefault(cond, 0)
        self.sum.setdefault(cond, 0.0)
        self.sq.setdefault(cond, 0.0)
        if run["found_all"]:
            self.n[cond] = n + 1
            self.sum[cond] += run["steps"]
            self.sq[cond] += float(run["steps"]) ** 2
        elif cond == "stasis":
            self.classes.add(run["failure"])

    def fails(self):
        """check_calibration.targets() on this table, Welch's p by the normal approximation."""
        means = {k: (self.sum[k] / self.n[k] if self.n[k] else None) for k in self.paper}
        p = welch_p(self.n["random"], self.sum["random"], self.sq["random"],
                    self.n["stasis+cyclic"], self.sum["stasis+cyclic"], self.sq["stasis+cyclic"])
        return targets(self.n, means, self.classes, p, self.paper)

    def misses(self):
        return [label(f) for f in self.fails()]


def label(fail):
    """A miss without its figure: 'stasis+noise mean 30788' -> 'stasis+noise mean'."""
    if fail.startswith("order"):
        return "order"
    if fail.endswith("/100"):
        return fail.split(" ")[0] + " found all"
    if fail.startswith("stasis failures"):
        return "stasis failures"
    return fail.rsplit(" ", 1)[0] if fail.split(" ")[-1][:1].isdigit() or fail.endswith("-") else fail


def tally(tables):
    passed, why = 0, {}
    for t in tables:
        fails = t.misses()
        passed += not fails
        for f in fails:
            why[f] = why.get(f, 0) + 1
    return passed, why


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=10000, help="trials per condition (pool size)")
    ap.add_argument("--seed", type=int, default=777)
    ap.add_argument("--scenario")
    ap.add_argument("--reactive", action="store_true", help="include the reactive condition")
    ap.add_argument("--max-steps", type=int, default=1000000)
    ap.add_argument("--resamples", type=int, default=4000)
    ap.add_argument("--out", help="keep (or reuse) the run's results.json in this directory")
    ap.add_argument("--unstuck", default="build/unstuck")
    args = ap.parse_args()
    if args.trials < 100 or args.trials % 100:
        ap.error("--trials: expected a positive multiple of 100")
    paper = paper_means(paper_rows(args.unstuck))
    conds = (["reactive"] if args.reactive else []) + list(paper)
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or tmp
        path = os.path.join(out, "results.json")
        if not os.path.exists(path):
            cmd = [args.unstuck, "reproduce", "--trials", str(args.trials), "--seed",
                   str(args.seed), "--conditions", ",".join(conds), "--out", out,
                   "--max-steps", str(args.max_steps)]
            if args.scenario:
                cmd += ["--scenario", args.scenario]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        with open(path) as f:
            res = json.load(f)
    pool = {c["name"]: c["runs"] for c in res["conditions"]}
    if (set(pool) != set(conds) or any(len(r) != args.trials for r in pool.values())
            or res["seed"] != args.seed or res["max_steps"] != args.max_steps):
        sys.exit(f"{path}: expected seed {args.seed}, step limit {args.max_steps} and "
                 f"{args.trials} trials of {','.join(conds)}; remove it or give those options")

    for k in conds:
        runs = pool[k]
        done = [r["steps"] for r in runs if r["found_all"]]
        mean = f"{sum(done) / len(done):.0f}" if done else "-"
        short = [s for s in done if s <= 60000]
        short_mean = f"{sum(short) / len(short):.0f}" if short else "-"
        over = "/".join(str(sum(1 for s in done if s > lim)) for lim in (60000, 200000, 500000))
        print(f"{k:>14}: found all in {len(done) / len(runs) * 100:5.1f} % of {len(runs)} trials,"
              f" mean {mean:>6} steps ({short_mean} over those of up to 60,000);"
              f" found all after over 60k/200k/500k steps: {over}")

    chunks = []
    for i in range(args.trials // 100):
        t = Table(paper)
        for k in conds:
            for r in pool[k][i * 100:(i + 1) * 100]:
                t.add(k, r)
        chunks.append(t)
    passed, why = tally(chunks)
    print(f"tables of 100 consecutive trials: every target holds on {passed} of {len(chunks)}"
          + ("" if not why else "; missed: " + ", ".join(f"{k} {v}" for k, v in sorted(why.items()))))

    rng = random.Random(args.seed)
    boot = []
    for _ in range(args.resamples):
        t = Table(paper)
        for k in conds:
            runs = pool[k]
            for _i in range(100):
                t.add(k, runs[rng.randrange(len(runs))])
        boot.append(t)
    passed, why = tally(boot)
    n = len(boot)
    print(f"resampled tables (bootstrap, {n}): every target holds on {passed / n * 100:.1f} %"
          + ("" if not why else "; missed: " + ", ".join(
              f"{k} {v / n * 100:.1f} %" for k, v in sorted(why.items()))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
