"""The calibration checks of docs/calibration.md, on top of ``unstuck.reproduce`` (a tool of
this repository, not part of the installed package: run it from a checkout with the package
installed):

  python tools/calibration.py check --seeds 1-20 [--scenario FILE] [--set KEY=VALUE ...]
      [--starts shared] [--max-steps N]
      Each seed's Table 1 (100 trials per condition) and which of the calibration targets hold:
      reactive finds all in 0 of 100; random, stasis+noise, stasis+cyclic in >= 97; stasis in
      75..97 with cycle failures only; mean steps stasis+cyclic < stasis+noise < random; each
      mean within a factor 1.5 of the paper's (the condition table's paper rows); random vs
      stasis+cyclic significant (Welch, p < 0.05). Exit status 0 if every target holds on every
      seed, 1 otherwise.
  python tools/calibration.py pool [--trials 10000] [--seed 777] [--reactive] [--resamples N]
      [--out DIR] [--scenario FILE] [--set ...]
      How often a table of 100 trials per condition meets every target, from one large run:
      its N/100 consecutive tables of 100, and tables resampled from the pool (bootstrap).
      Welch's test from each table's counts, means and sds. With --out DIR the run's
      results.json is kept there and reused.
  python tools/calibration.py paper [--samples N] [--seed S]
      The same targets on the paper's own Table 1 resampled from its means and sds (normal
      approximation: an upper bound for the paper's system, whose stasis+noise sd suggests a
      heavy tail).
  python tools/calibration.py paired --seeds 61-100 [--long 60000]
      stasis+noise and stasis+cyclic against the stasis agent start by start (shared starts):
      their mean steps split by whether the stasis trial found all, the long trials, and how
      they spread over the seeds.
  python tools/calibration.py variants [KEY=VALUE[+KEY=VALUE...] ...] [--write FILE]
      One-at-a-time variants of the scenario (the baseline first), one line each: every
      condition's found-all count, mean steps and failures. KEY is a --set key or a shorthand
      for the network's lists: neuron.NAME.field (neuron.LSI.time_constant=3) and
      synapse.FROM>TO.field (synapse.LMI>RM.weight=0). --write FILE writes the one variant given
      as a scenario file instead. A sweep (python -m unstuck.sweep, docs/sweeps.md) runs such
      variants on many cores; this prints them.

Bad arguments exit 2 naming them.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import random
import statistics
import sys
import tempfile
from typing import Dict, List, Optional

import unstuck
from unstuck._unstuck import _welch_t_test

# --- the targets ------------------------------------------------------------------------------


def paper_rows() -> Dict[str, dict]:
    """The paper's row of every condition that has one, in the table's order:
    {name: {"found_all", "mean_steps", "sd_steps", "trials", "note"}}."""
    return {c["name"]: c["paper"] for c in unstuck.conditions() if c["paper"] is not None}


def paper_means(rows) -> Dict[str, float]:
    """{name: the paper's mean steps} of the rows that give one. `rows` maps names to paper
    rows, as paper_rows() returns them or results.json's conditions carry them."""
    return {k: v["mean_steps"] for k, v in rows.items()
            if v is not None and v["mean_steps"] is not None}


def results_paper_means(res) -> Dict[str, float]:
    """paper_means() of the paper rows a results.json carries."""
    return paper_means({c["name"]: c["paper"] for c in res["conditions"]})


def seeds(text: str) -> List[int]:
    """'1-10,15' -> [1, ..., 10, 15]."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def targets(found, means, stasis_failures, p_random_sc, paper) -> List[str]:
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


def check_results(res):
    """The conditions of a results.json by name, and the targets its table misses."""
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


# --- pool -------------------------------------------------------------------------------------


def welch_p(a_n, a_sum, a_sq, b_n, b_sum, b_sq) -> float:
    """Two-sided p of Welch's t from count, sum and sum of squares: the core's test (the one
    results.json's comparisons report), 1 where it has none (fewer than 2 values, no spread)."""
    if a_n < 2 or b_n < 2:
        return 1.0

    def mean_sd(n, total, sq):
        mean = total / n
        return mean, math.sqrt(max(0.0, (sq - n * mean * mean) / (n - 1)))

    (ma, sa), (mb, sb) = mean_sd(a_n, a_sum, a_sq), mean_sd(b_n, b_sum, b_sq)
    r = _welch_t_test(a_n, ma, sa, b_n, mb, sb)
    return 1.0 if r is None else r[2]


class Table:
    """One table of 100 trials per condition, accumulated trial by trial; `paper` is the
    paper's mean of each condition that has one (paper_means())."""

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
        """targets() on this table."""
        means = {k: (self.sum[k] / self.n[k] if self.n[k] else None) for k in self.paper}
        p = welch_p(self.n["random"], self.sum["random"], self.sq["random"],
                    self.n["stasis+cyclic"], self.sum["stasis+cyclic"], self.sq["stasis+cyclic"])
        return targets(self.n, means, self.classes, p, self.paper)

    def misses(self):
        return [label(f) for f in self.fails()]


def label(fail: str) -> str:
    """A miss without its figure: 'stasis+noise mean 30788' -> 'stasis+noise mean'."""
    if fail.startswith("order"):
        return "order"
    if fail.endswith("/100"):
        return fail.split(" ")[0] + " found all"
    if fail.startswith("stasis failures"):
        return "stasis failures"
    return fail.rsplit(" ", 1)[0] if fail.split(" ")[-1][:1].isdigit() or fail.endswith("-") \
        else fail


def tally(tables):
    passed, why = 0, {}
    for t in tables:
        fails = t.misses()
        passed += not fails
        for f in fails:
            why[f] = why.get(f, 0) + 1
    return passed, why


# --- variants ---------------------------------------------------------------------------------


class BadVariant(ValueError):
    pass


def settings(variant: str, scenario: dict) -> List[str]:
    """The --set settings of a variant KEY=VALUE[+KEY=VALUE...], its shorthands resolved
    against the scenario (a dict of its TOML)."""
    out = []
    for kv in filter(None, variant.split("+")):
        key, eq, value = kv.partition("=")
        if not eq:
            raise BadVariant(f"{kv}: expected KEY=VALUE")
        head, _, rest = key.partition(".")
        name, _, field = rest.rpartition(".")
        if head == "neuron" and name:
            found = [i for i, n in enumerate(scenario["network"]["neurons"]) if n["name"] == name]
            if not found:
                raise BadVariant(f"{kv}: no neuron named {name}")
            keys = [f"network.neurons[{i}].{field}" for i in found]
        elif head == "synapse" and ">" in name:
            source, _, target = name.partition(">")
            found = [i for i, s in enumerate(scenario["network"]["synapses"])
                     if s["from"] == source and s["to"] == target]
            if not found:
                raise BadVariant(f"{kv}: no synapse from {source} to {target}")
            keys = [f"network.synapses[{i}].{field}" for i in found]
        else:
            keys = [key]
        out += [f"{k}={value}" for k in keys]
    return out


def scenario_of(path: Optional[str], sets: List[str]) -> "unstuck.Scenario":
    s = unstuck.Scenario.load(path) if path else unstuck.Scenario.paper()
    for setting in sets:
        key, _, value = setting.partition("=")
        s.set(key, value)
    return s


def cell(c) -> str:
    """A condition of results.json as `variants` prints it: found all, mean steps, failures."""
    mean = c["mean_steps"]
    fails = ",".join(f"{n}{k[0]}" for k, n in c["failures"].items() if n)
    return (f"{c['name']} {c['found_all']}/{c['trials']} "
            f"{'-' if mean is None else round(mean)}{' (' + fails + ')' if fails else ''}")


# --- the commands -----------------------------------------------------------------------------


def _toml_dict(s: "unstuck.Scenario") -> dict:
    try:
        import tomllib
    except ModuleNotFoundError:
        import tomli as tomllib
    return tomllib.loads(s.to_toml())


def cmd_check(args) -> int:
    passed = checked = 0
    names = list(paper_rows())  # the conditions the paper ran
    scenario = scenario_of(args.scenario, args.set)
    print("seed  " + "  ".join(f"{n:>18}" for n in names) + "  targets")
    for seed in args.seeds:
        res = unstuck.reproduce(conditions=names, seed=seed, max_steps=args.max_steps,
                                scenario=scenario, starts=args.starts)
        c, fails = check_results(res)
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


def cmd_pool(args, parser) -> int:
    if args.trials < 100 or args.trials % 100:
        parser.error("--trials: expected a positive multiple of 100")
    paper = paper_means(paper_rows())
    conds = (["reactive"] if args.reactive else []) + list(paper)
    scenario = scenario_of(args.scenario, args.set)
    path = os.path.join(args.out, "results.json") if args.out else None
    if path and os.path.exists(path):
        with open(path) as f:
            res = json.load(f)
    else:
        res = unstuck.reproduce(conditions=conds, seed=args.seed, trials=args.trials,
                                max_steps=args.max_steps, scenario=scenario)
        if path:
            os.makedirs(args.out, exist_ok=True)
            with tempfile.NamedTemporaryFile("w", dir=args.out, delete=False) as f:
                json.dump(res, f, indent=2)
            os.replace(f.name, path)
    pool = {c["name"]: c["runs"] for c in res["conditions"]}
    if (set(pool) != set(conds) or any(len(r) != args.trials for r in pool.values())
            or res["seed"] != args.seed or res["max_steps"] != args.max_steps):
        print(f"calibration.py: {path}: expected seed {args.seed}, step limit "
              f"{args.max_steps} and {args.trials} trials of {','.join(conds)}; remove it or "
              f"give those options", file=sys.stderr)
        return 1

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
          + ("" if not why else "; missed: " + ", ".join(f"{k} {v}"
                                                         for k, v in sorted(why.items()))))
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


def cmd_paper(args) -> int:
    # The conditions with a mean and sd: (trials, found all, mean, sd).
    paper = {k: (r["trials"], r["found_all"], r["mean_steps"], r["sd_steps"])
             for k, r in paper_rows().items() if r["mean_steps"] is not None}
    rng = random.Random(args.seed)
    every = order = count = bounds = 0
    for _ in range(args.samples):
        # A count that is certain (all found all) takes no draws.
        found = {k: trials if all_found == trials else
                 sum(rng.random() < all_found / trials for _ in range(trials))
                 for k, (trials, all_found, _, _) in paper.items()}
        mean = {k: rng.gauss(mu, sd / math.sqrt(found[k])) for k, (_, _, mu, sd) in paper.items()}
        o = mean["stasis+cyclic"] < mean["stasis+noise"] < mean["random"]
        c = 75 <= found["stasis"] <= 97
        b = all(mu / 1.5 <= mean[k] <= mu * 1.5 for k, (_, _, mu, _) in paper.items())
        order += o
        count += c
        bounds += b
        every += o and c and b
    n = args.samples
    print(f"{n} resampled experiments of the paper's Table 1 (normal approximation):")
    print(f"  order s+c < s+n < random   {order / n:7.2%}")
    print(f"  stasis found all in 75..97 {count / n:7.2%}")
    print(f"  every mean within 1.5x     {bounds / n:7.2%}")
    print(f"  every target               {every / n:7.2%}")
    return 0


PAIRED = ["stasis", "stasis+noise", "stasis+cyclic"]


def _mean_found(trials):
    steps = [t["steps"] for t in trials if t["found_all"]]
    return f"{statistics.mean(steps) / 1000:.1f}k" if steps else "-"


def cmd_paired(args) -> int:
    rows = []  # (seed, stasis run, stasis+noise run, stasis+cyclic run), one per start
    scenario = scenario_of(args.scenario, args.set)
    for seed in args.seeds:
        res = unstuck.reproduce(conditions=PAIRED, seed=seed, starts="shared", scenario=scenario)
        runs = {c["name"]: c["runs"] for c in res["conditions"]}
        rows += [(seed, *(runs[n][k] for n in PAIRED)) for k in range(len(runs["stasis"]))]
    went = [r for r in rows if r[1]["found_all"]]
    looped = [r for r in rows if not r[1]["found_all"]]
    print(f"{len(rows)} starts over {len(args.seeds)} seeds (shared starts); mean steps of the "
          "trials that found all:")
    print(f"  {'':44} {'stasis':>8} {'s+noise':>8} {'s+cyclic':>8}")
    for name, subset in (("all starts", rows),
                         (f"starts where stasis found all ({len(went)})", went),
                         (f"starts where stasis did not ({len(looped)})", looped)):
        print(f"  {name:44} " + " ".join(f"{_mean_found([r[i] for r in subset]):>8}"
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
        spread = collections.Counter(per_seed.get(s, 0) for s in args.seeds)
        print("  seeds with 0, 1, 2, ... such trials: " +
              ", ".join(f"{n}: {spread[n]}" for n in sorted(spread)))
    sc_means = []
    for seed in args.seeds:
        steps = [r[3]["steps"] for r in rows if r[0] == seed and r[3]["found_all"]]
        if steps:
            sc_means.append(statistics.mean(steps))
    if len(sc_means) > 1:
        print(f"stasis+cyclic's per-seed mean: {statistics.mean(sc_means) / 1000:.1f}k, "
              f"sd {statistics.stdev(sc_means) / 1000:.1f}k over seeds")
    return 0


def cmd_variants(args, parser) -> int:
    if args.write and len(args.variant) != 1:
        parser.error("--write takes exactly one variant")
    base = scenario_of(args.scenario, [])
    table = _toml_dict(base)
    made = []
    for variant in ([] if args.write else [""]) + args.variant:
        try:
            s = scenario_of(args.scenario, settings(variant, table))
        except (BadVariant, ValueError) as e:
            print(f"calibration.py: {variant}: {e}", file=sys.stderr)
            return 2
        made.append((variant, s))
    if args.write:
        text = made[0][1].to_toml()
        d = os.path.dirname(os.path.abspath(args.write))
        with tempfile.NamedTemporaryFile("w", dir=d, delete=False) as f:
            f.write(text)
        os.replace(f.name, args.write)
        return 0
    for variant, s in made:
        res = unstuck.reproduce(conditions=args.conditions.split(",") if args.conditions else None,
                                seed=args.seed, trials=args.trials, max_steps=args.max_steps,
                                scenario=s)
        print(f"{variant or 'baseline'}: " + " | ".join(map(cell, res["conditions"])), flush=True)
    return 0


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


def _seed_list(text: str) -> List[int]:
    try:
        return seeds(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers and ranges like 61-100,7, got {text!r}") from None


def main(argv: Optional[List[str]] = None) -> int:
    ap = _Parser(prog="python tools/calibration.py", description=__doc__,
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def scenario_options(p):
        p.add_argument("--scenario", help="a scenario file (default: the built-in one)")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="a scenario setting, as unstuck reproduce --set (repeatable)")

    p = sub.add_parser("check", help="each seed's table against the calibration targets")
    p.add_argument("--seeds", type=_seed_list, default=seeds("1-10"))
    p.add_argument("--max-steps", type=int, default=1_000_000)
    p.add_argument("--starts", choices=["independent", "shared"], default="independent")
    scenario_options(p)
    p = sub.add_parser("pool", help="pass rate of tables of 100 from one large run")
    p.add_argument("--trials", type=int, default=10000, help="trials per condition (pool size)")
    p.add_argument("--seed", type=int, default=777)
    p.add_argument("--reactive", action="store_true", help="include the reactive condition")
    p.add_argument("--max-steps", type=int, default=1_000_000)
    p.add_argument("--resamples", type=int, default=4000)
    p.add_argument("--out", help="keep (or reuse) the run's results.json in this directory")
    scenario_options(p)
    p = sub.add_parser("paper", help="the paper's Table 1, resampled, against the targets")
    p.add_argument("--samples", type=int, default=200000, help="resampled experiments")
    p.add_argument("--seed", type=int, default=1)
    p = sub.add_parser("paired", help="stasis+noise and stasis+cyclic start by start")
    p.add_argument("--seeds", type=_seed_list, default=seeds("61-100"))
    p.add_argument("--long", type=int, default=60000, help="a long trial: more steps than this")
    scenario_options(p)
    p = sub.add_parser("variants", help="one-at-a-time variants of the scenario")
    p.add_argument("variant", nargs="*", help="KEY=VALUE[+KEY=VALUE...]")
    p.add_argument("--scenario", help="a scenario file (default: the built-in one)")
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-steps", type=int, default=300000)
    p.add_argument("--conditions", help="comma-separated (default: all)")
    p.add_argument("--write", metavar="FILE",
                   help="write the one variant given as a scenario file and stop")
    args = ap.parse_args(argv)
    parser = sub.choices[args.command]
    try:
        if args.command == "check":
            return cmd_check(args)
        if args.command == "pool":
            if args.resamples < 1:
                parser.error("--resamples: expected at least 1")
            return cmd_pool(args, parser)
        if args.command == "paper":
            if args.samples < 1:
                parser.error("--samples: expected at least 1")
            return cmd_paper(args)
        if args.command == "paired":
            return cmd_paired(args)
        return cmd_variants(args, parser)
    except ValueError as e:  # a bad scenario, setting or value, named by the extension
        print(f"calibration.py: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
