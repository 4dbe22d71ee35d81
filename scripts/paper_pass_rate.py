#!/usr/bin/env python3
"""How often would the paper's own Table 1 meet issue 2's calibration targets on a fresh seed?

Resamples the paper's experiment from its reported figures, the paper rows of the condition
table (`unstuck conditions --json`): each condition's mean is drawn from a normal distribution
with the paper's mean and standard error (sd / sqrt(n), n the trials that found all), and the
found-all count of a condition that did not always find all (the stasis agent's 90 of 100) from
a binomial(trials, found / trials). Then
checks the targets that depend on those numbers: stasis finds all in 75..97; stasis+cyclic <
stasis+noise < random in mean; each mean within a factor 1.5 of the paper's. (Random,
stasis+noise and stasis+cyclic found all in 100 of 100 in the paper, so ">= 97" always holds;
reactive's 0 of 100 too.)

The normal approximation ignores the heavy right tail that the paper's stasis+noise sd (13,869
for a mean of 18,505) suggests, so the rate it gives is an upper bound for the paper's system.

  python3 scripts/paper_pass_rate.py [--samples N] [--seed S] [--unstuck build/unstuck]
"""

import argparse
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_calibration import paper_rows  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=200000, help="resampled experiments")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--unstuck", default="build/unstuck", help="whose condition table to read")
    args = ap.parse_args()
    if args.samples < 1:
        ap.error("--samples: expected at least 1")
    # The conditions with a mean and sd: (trials, found all, mean, sd).
    paper = {k: (r["trials"], r["found_all"], r["mean_steps"], r["sd_steps"])
             for k, r in paper_rows(args.unstuck).items() if r["mean_steps"] is not None}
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


if __name__ == "__main__":
    main()
