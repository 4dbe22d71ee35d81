#!/usr/bin/env python3
"""Escaping MountainCar's valley with the detectors (docs/python.md, "Demonstration").

A greedy policy, "push towards the goal" (always right), never reaches the flag of Gymnasium's
MountainCar-v0 or MountainCarContinuous-v0: the engine is too weak to climb, and the car
settles into a steady oscillation in the valley (period ~76 steps, ~84 continuous). That
oscillation is cyclic behaviour; under `unstuck.wrappers.UnstuckWrapper` the cycle detector sees it,
the gate opens, and the greedy actions are perturbed until the car gets out.

For each condition the script runs one episode per seed (seeds 0 .. episodes-1) and prints the
episodes that reached the goal with a Wilson 95 % interval and the steps of those that did:

    python examples/mountain_car.py                         # MountainCar-v0, 100 episodes
    python examples/mountain_car.py --env continuous        # MountainCarContinuous-v0
    python examples/mountain_car.py --episodes 20 --max-steps 200
    python examples/mountain_car.py --measure               # the greedy oscillation itself

Conditions: the greedy policy alone; under the wrapper with a new perturbation every step
(hold 1); under the wrapper with perturbations held for `--hold` steps (about a quarter of the
oscillation's period, the time a push must last to add energy); and, for reference, random
actions held as long with no detectors at all.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import gymnasium as gym
import numpy as np

import unstuck
from unstuck.wrappers import UnstuckWrapper

ENVS = {"discrete": "MountainCar-v0", "continuous": "MountainCarContinuous-v0"}


def params_for(kind: str) -> unstuck.DetectorParams:
    """Detector constants in MountainCar's units: time in env steps (dt = 1), position and
    velocity as they are (sensors = the observation)."""
    return unstuck.DetectorParams(
        dt=1.0,  # one sample per env step; every rate below is per step
        # Stasis: only a car at rest (the watched values change by less than 1e-4 per step on
        # average) counts as static; MountainCar's greedy failure is an oscillation instead.
        tau_s=1e-4,
        k2=0.01,
        k1=0.05,
        # Cycle: the threshold adapts over ~500 steps (1 / alpha_tau), several periods; two
        # successive intervals between upward crossings that differ by < 3 steps are similar
        # (they differ by 0 or 1 step in the greedy oscillation); each similar interval adds
        # 0.2, two sensors give two per period, so c saturates within ~3 periods, and it decays
        # by 0.001 per step (~1,000 steps from 1 to 0).
        alpha_tau=0.002,
        window=3.0,
        k4=0.2,
        k3=0.001,
        # Gate: Discrete, the probability of a random action is gate / w_max, so w_max = 1
        # lets it reach 1; continuous, the gate is the noise's standard deviation in action
        # units (the action is clipped to [-1, 1]), so w_max = 2 can saturate either way.
        w_max=1.0 if kind == "discrete" else 2.0,
        tau_sigma=0.4,
        lambda_=2.0,
    )


def greedy(kind: str):
    return 2 if kind == "discrete" else np.array([1.0], dtype=np.float32)


def only_gains(reward: float) -> float:
    # MountainCar's rewards are a cost per step (-1, or -0.1 a^2) and a bonus at the goal; the
    # detectors treat any non-zero reward as success, so only the bonus is passed on.
    return max(reward, 0.0)


def run_episode(env, kind: str, seed: int, policy) -> tuple[bool, int]:
    env.reset(seed=seed)
    steps = 0
    while True:
        _, _, terminated, truncated, _ = env.step(policy())
        steps += 1
        if terminated or truncated:
            return bool(terminated), steps


class HeldRandom:
    """Random actions, each held for `hold` steps, from the env's seeded generator."""

    def __init__(self, env, hold: int):
        self.env, self.hold, self.left, self.action = env, hold, 0, None

    def __call__(self):
        if self.left == 0:
            self.action = self._draw()
            self.left = self.hold
        self.left -= 1
        return self.action

    def _draw(self):
        space, rng = self.env.action_space, self.env.unwrapped.np_random
        if isinstance(space, gym.spaces.Discrete):
            return int(rng.integers(space.n))
        return rng.uniform(space.low, space.high).astype(space.dtype)


def measure(kind: str, seeds: int, steps: int = 1000) -> None:
    """The greedy policy's oscillation, which the detector constants are chosen from: its period
    (steps between upward crossings of the mean position), its position range and the mean
    absolute change of the observation per step (the stasis detector's rate at dt = 1)."""
    periods, lows, highs, rates = [], [], [], []
    for seed in range(seeds):
        env = gym.make(ENVS[kind], max_episode_steps=steps + 1)
        obs, _ = env.reset(seed=seed)
        xs, previous = [], np.asarray(obs, dtype=np.float64)
        for _ in range(steps):
            obs, *_ = env.step(greedy(kind))
            now = np.asarray(obs, dtype=np.float64)
            rates.append(np.abs(now - previous).mean())
            xs.append(now[0])
            previous = now
        xs = np.array(xs[100:])  # past the first swing
        up = np.flatnonzero((xs[:-1] < xs.mean()) & (xs[1:] >= xs.mean()))
        periods += np.diff(up).tolist()
        lows.append(xs.min())
        highs.append(xs.max())
    r = np.array(rates)
    print(f"greedy on {ENVS[kind]}, seeds 0-{seeds - 1}, {steps} steps: period "
          f"{min(periods)}-{max(periods)} steps (median {statistics.median(periods):.0f}); "
          f"position from {min(lows):.2f}..{max(lows):.2f} to {min(highs):.2f}..{max(highs):.2f}; "
          f"mean |change| per step: min {r.min():.1e}, 1st percentile {np.percentile(r, 1):.1e}, "
          f"median {np.median(r):.1e}")


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (Wilson 1927, JASA 22:209)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def run_condition(kind: str, name: str, episodes: int, max_steps: int, hold: int):
    results = []
    for seed in range(episodes):
        env = gym.make(ENVS[kind], max_episode_steps=max_steps)
        if name == "greedy":
            policy = lambda: greedy(kind)  # noqa: E731
        elif name.startswith("wrapper"):
            env = UnstuckWrapper(
                env,
                params=params_for(kind),
                perturb=1.0,
                reward=only_gains,
                hold=1 if name == "wrapper, hold 1" else hold,
            )
            policy = lambda: greedy(kind)  # noqa: E731
        else:
            policy = HeldRandom(env, hold)
        results.append(run_episode(env, kind, seed, policy))
        env.close()
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", choices=sorted(ENVS), default="discrete")
    ap.add_argument("--episodes", type=int, default=100, help="seeds 0 .. N-1 (default 100)")
    ap.add_argument("--max-steps", type=int, default=2000, help="episode step limit (2000)")
    ap.add_argument("--hold", type=int, default=20, help="steps a perturbation is held (20)")
    ap.add_argument("--measure", action="store_true",
                    help="only measure the greedy policy's oscillation (period, range, rate)")
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.max_steps < 1 or args.hold < 1:
        ap.error("--episodes, --max-steps and --hold must be at least 1")
    if args.measure:
        measure(args.env, min(args.episodes, 20))
        return 0

    print(f"{ENVS[args.env]}, {args.episodes} episodes (seeds 0-{args.episodes - 1}), "
          f"at most {args.max_steps} steps each; unstuck {unstuck.__version__}, "
          f"gymnasium {gym.__version__}")
    print(f"detectors: {params_for(args.env)}")
    print()
    print("| condition | reached the goal | Wilson 95 % | steps to the goal: median | mean | range |")
    print("| --- | --- | --- | --- | --- | --- |")
    conditions = ["greedy", "wrapper, hold 1", f"wrapper, hold {args.hold}",
                  f"random actions, hold {args.hold}"]
    start = time.perf_counter()
    for name in conditions:
        results = run_condition(args.env, name, args.episodes, args.max_steps, args.hold)
        steps = [s for reached, s in results if reached]
        lo, hi = wilson(len(steps), len(results))
        if steps:
            cells = (f"{statistics.median(steps):.0f}", f"{statistics.mean(steps):.0f}",
                     f"{min(steps)}-{max(steps)}")
        else:
            cells = ("-", "-", "-")
        print(f"| {name} | {len(steps)}/{len(results)} | {lo:.2f}-{hi:.2f} | "
              + " | ".join(cells) + " |")
    print(f"\n({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
