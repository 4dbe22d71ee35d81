#!/usr/bin/env python3
"""How often would the paper's own Table 1 meet issue 2's calibration targets on a fresh seed?

Resamples the paper's experiment from its reported figures: each condition's mean of 100 trials
is drawn from a normal distribution with the paper's mean and standard error (sd / sqrt(n), n the
trials that found all), and the stasis agent's found-all count from a binomial(100, 0.9). Then
checks the targets that depend on those numbers: stasis finds all in 75..97; stasis+cyclic <
stasis+noise < random in mean; each mean within a factor 1.5 of the paper's. (Random,
stasis+noise and stasis+cyclic found all in 100 of 100 in the paper, so ">= 97" always holds;
reactive's 0 of 100 too.)

The normal approximation ignores the heavy right tail that the paper's stasis+noise sd (13,869
for a mean of 18,505) suggests, so the rate it gives is an upper bound for the paper's system.

  python3 scripts/paper_pass_rate.py [--samples N] [--seed S]
"""

import argparse
import math
import random

PAPER = {  # condition: (mean, sd) of steps over the trials that found all food
    "random": (25868, 12999),
    "stasis": (15074, 9476),
    "stasis+noise": (18505, 13869),
    "stasis+cyclic": (15438, 8587),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=200000, help="resampled experiments")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    if args.samples < 1:
        ap.error("--samples: expected at least 1")
    rng = random.Random(args.seed)
    every = order = count = bounds = 0
    for _ in range(args.samples):
        found = sum(rng.random() < 0.9 for _ in range(100))
        mean = {}
        for name, (mu, sd) in PAPER.items():
            n = found if name == "stasis" else 100
            mean[name] = rng.gauss(mu, sd / math.sqrt(n))
        o = mean["stasis+cyclic"] < mean["stasis+noise"] < mean["random"]
        c = 75 <= found <= 97
        b = all(PAPER[k][0] / 1.5 <= mean[k] <= PAPER[k][0] * 1.5 for k in PAPER)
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
