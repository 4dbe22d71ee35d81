#!/usr/bin/env python3
"""The fitted detectors on environments no one here wrote (docs/detectors.md, "Fitted to other
environments").

For each of CartPole-v1, MountainCar-v0 and HalfCheetah-v5 (MuJoCo), the script records normal
running under a random and a scripted policy, fits the detectors to it
(`unstuck.fit_detectors`, budget 1 %), and then runs stuck and looping episodes that are labelled
by construction: normal running for a while, then from a known step on a policy that is stuck or
loops (a frozen action, a replay of the last actions in a loop, two actions in alternation,
MountainCar's greedy push in the valley). For the fitted detectors, the unfitted defaults and
two baselines of the field it prints the false-alarm rate on fresh normal episodes and, per kind
of fault, the miss rate and the median latency from the switch:

    pip install 'gymnasium[mujoco]>=1.0,<2'            # or: pip install '.[envs]'
    python examples/fit_environments.py                 # all three, the table of docs/detectors.md
    python examples/fit_environments.py --env CartPole-v1 --episodes 5
    python examples/fit_environments.py --forager       # the forager line only

Flags: a detector set flags a step when the stasis, cyclic or recurrence level is above 0.5
(fitted and defaults alike). Baselines: the reward timeout flags once the episode's return has
not reached a new maximum for the detection time; the displacement checker (Nav2's
SimpleProgressChecker rule, radius 0.5 in the env's length unit, allowance the detection time)
reads the positional part of the observation only (the cart's x, the car's position, the
cheetah's x). The detectors read the whole observation, reward 0 (CartPole's +1 per step would
reset the stasis level at every step).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys

import gymnasium as gym
import numpy as np

import unstuck

BUDGET = 0.01
LEVEL = 0.5


# ---- Environments and their policies ------------------------------------------------------


class Env:
    """One environment: how to make it, its step, the detection time, its policies."""

    def __init__(self, name, dt, detection, make, position, normal_episodes, prefix, fault_steps):
        self.name, self.dt, self.detection = name, dt, detection
        self.make, self.position = make, position
        self.normal_episodes, self.prefix, self.fault_steps = normal_episodes, prefix, fault_steps


def cartpole_scripted(obs, rng):
    x, v, theta, omega = obs
    return int(theta + 0.5 * omega + 0.01 * x + 0.05 * v > 0)


def mountaincar_scripted(obs, rng):
    # Push the way the car moves: pumps energy, reaches the flag in about 100 steps.
    return 2 if obs[1] >= 0 else 0


class SmoothRandom:
    """A continuous policy whose actions follow an Ornstein-Uhlenbeck process (smooth random
    exploration)."""

    def __init__(self, size, theta=0.15, sigma=0.3):
        self.a = np.zeros(size)
        self.theta, self.sigma = theta, sigma

    def __call__(self, obs, rng):
        self.a += -self.theta * self.a + self.sigma * rng.standard_normal(self.a.shape)
        return np.clip(self.a, -1.0, 1.0)


def envs():
    def cheetah():
        return gym.make("HalfCheetah-v5", exclude_current_positions_from_observation=False,
                        max_episode_steps=100_000)

    return {
        "CartPole-v1": Env("CartPole-v1", 0.02, 2.0,
                           lambda: gym.make("CartPole-v1", max_episode_steps=100_000),
                           lambda obs: obs[0], 40, 300, 1_000),
        "MountainCar-v0": Env("MountainCar-v0", 1.0, 50.0,
                              lambda: gym.make("MountainCar-v0", max_episode_steps=100_000),
                              lambda obs: obs[0], 60, 200, 1_000),
        "HalfCheetah-v5": Env("HalfCheetah-v5", 0.05, 5.0, cheetah, lambda obs: obs[0], 12,
                              300, 1_000),
    }


def sensors_of(env, obs):
    # The cheetah's x grows without bound while it runs: its observation without x (the
    # environment's default) feeds the detectors, x only the displacement checker.
    return np.asarray(obs[1:] if env.name.startswith("HalfCheetah") else obs, dtype=np.float64)


def normal_policies(env, gym_env):
    if env.name == "CartPole-v1":
        return {"random": lambda o, r: int(r.integers(2)), "scripted": cartpole_scripted}
    if env.name == "MountainCar-v0":
        return {"random": lambda o, r: int(r.integers(3)), "scripted": mountaincar_scripted}
    size = gym_env.action_space.shape[0]
    return {"random": lambda o, r: r.uniform(-1, 1, size), "scripted": SmoothRandom(size)}


def step_limit(env, policy_name):
    # Normal episodes: CartPole's and MountainCar's own limits (500, 200 steps); the cheetah's
    # 1,000.
    return {"CartPole-v1": 500, "MountainCar-v0": 200}.get(env.name, 1_000)


def run_episode(env, gym_env, policy, steps, seed, rng, record_actions=None):
    """Runs up to `steps` steps; returns (sensors, positions, rewards, ended)."""
    obs, _ = gym_env.reset(seed=seed)
    xs, pos, rew = [sensors_of(env, obs)], [env.position(obs)], [0.0]
    for _ in range(steps - 1):
        action = policy(obs, rng)
        if record_actions is not None:
            record_actions.append(action)
        obs, reward, terminated, truncated, _ = gym_env.step(action)
        xs.append(sensors_of(env, obs))
        pos.append(env.position(obs))
        rew.append(float(reward))
        if terminated or truncated:
            return np.array(xs), np.array(pos), np.array(rew), True
    return np.array(xs), np.array(pos), np.array(rew), False


# ---- Faults ----------------------------------------------------------------------------------


def faults(env, gym_env):
    """name -> (kind, prefix steps, factory(actions so far, rng) -> policy)."""
    discrete = isinstance(gym_env.action_space, gym.spaces.Discrete)

    def frozen(history, rng):
        a = history[-1] if history else (1 if discrete else np.zeros(gym_env.action_space.shape))
        if not discrete:
            a = np.zeros(gym_env.action_space.shape)  # the cheetah let go: it comes to rest
        return lambda o, r: a

    def repeating(history, rng):
        loop = list(history[-25:]) or [0]
        state = {"k": 0}

        def policy(o, r):
            a = loop[state["k"] % len(loop)]
            state["k"] += 1
            return a

        return policy

    def alternating(history, rng):
        if discrete:
            pair = (0, gym_env.action_space.n - 1)
            hold = 1
        else:
            a = rng.uniform(-1, 1, gym_env.action_space.shape)
            pair, hold = (a, -a), 5
        state = {"k": 0}

        def policy(o, r):
            x = pair[(state["k"] // hold) % 2]
            state["k"] += 1
            return x

        return policy

    out = {
        "frozen": ("stuck" if not discrete else "frozen action", env.prefix, frozen),
        "repeating": ("looping", env.prefix, repeating),
        "two-action": ("looping", env.prefix, alternating),
    }
    if env.name == "MountainCar-v0":
        out["greedy-valley"] = ("looping", 0, lambda h, r: (lambda o, rr: 2))
    return out


def fault_episode(env, gym_env, prefix_policy, make_fault, prefix, seed, rng):
    """Normal running for `prefix` steps, then the fault: (sensors, positions, rewards, switch,
    ended early)."""
    obs, _ = gym_env.reset(seed=seed)
    history = []
    xs, pos, rew = [sensors_of(env, obs)], [env.position(obs)], [0.0]
    policy = prefix_policy
    total = prefix + env.fault_steps
    for k in range(1, total):
        if k == prefix or (prefix == 0 and k == 1):
            policy = make_fault(history, rng)
        action = policy(obs, rng)
        history.append(action)
        obs, reward, terminated, truncated, _ = gym_env.step(action)
        xs.append(sensors_of(env, obs))
        pos.append(env.position(obs))
        rew.append(float(reward))
        if terminated or truncated:
            return np.array(xs), np.array(pos), np.array(rew), prefix, k < prefix + 1
    return np.array(xs), np.array(pos), np.array(rew), prefix, False


# ---- Detectors and baselines -----------------------------------------------------------------


def detector_flags(params, sensors):
    s, c, r = unstuck.detector_levels(params, np.ascontiguousarray(sensors))
    return (s > LEVEL) | (c > LEVEL) | (r > LEVEL)


def reward_timeout_flags(rewards, dt, allowance):
    ret = np.cumsum(rewards)
    flags = np.zeros(len(rewards), dtype=bool)
    best, best_at = -math.inf, 0
    for k, x in enumerate(ret):
        if x > best:
            best, best_at = x, k
        flags[k] = (k - best_at) * dt > allowance
    return flags


def displacement_flags(positions, dt, allowance, radius=0.5):
    # Nav2 SimpleProgressChecker: a new baseline whenever the pose is more than the radius from
    # it; no progress once the baseline is older than the allowance.
    flags = np.zeros(len(positions), dtype=bool)
    base, base_at = positions[0], 0
    for k, x in enumerate(positions):
        if abs(x - base) > radius:
            base, base_at = x, k
        flags[k] = (k - base_at) * dt > allowance
    return flags


def scorers(env, fitted):
    defaults = unstuck.DetectorParams(dt=env.dt)
    return {
        "fitted": lambda e: detector_flags(fitted, e[0]),
        "defaults": lambda e: detector_flags(defaults, e[0]),
        "reward-timeout": lambda e: reward_timeout_flags(e[2], env.dt, env.detection),
        "displacement": lambda e: displacement_flags(e[1], env.dt, env.detection),
    }


def median_text(values):
    return f"{statistics.median(values):.2f} s" if values else "undetected"


def evaluate(env, episodes_scale=1.0, seed=1):
    rng = np.random.default_rng(seed)
    gym_env = env.make()
    policies = normal_policies(env, gym_env)
    n_normal = max(2, int(env.normal_episodes * episodes_scale))
    # Normal running to fit on, then fresh normal episodes to judge false alarms on.
    # The policies' episodes interleaved, so that the fit's held-out last recordings have both.
    train, fresh = [], []
    for i in range(n_normal):
        for name, policy in policies.items():
            ep = run_episode(env, gym_env, policy, step_limit(env, name), 10_000 + i, rng)
            train.append(ep[0])
            fresh.append(run_episode(env, gym_env, policy, step_limit(env, name), 20_000 + i, rng))
    long_enough = [t for t in train if len(t) >= 4]
    params, report = unstuck.fit_detectors(long_enough, dt=env.dt, detection_time=env.detection,
                                           false_alarm_rate=BUDGET)
    score = scorers(env, params)
    rows = {name: {"fa": None, "faults": {}} for name in score}
    normal_steps = sum(len(e[0]) for e in fresh)
    for name, f in score.items():
        flagged = sum(int(f(e).sum()) for e in fresh)
        rows[name]["fa"] = flagged / normal_steps
    n_fault = max(2, int(10 * episodes_scale))
    prefix_policy = policies["scripted"] if env.name != "MountainCar-v0" else policies["random"]
    ended = {}
    for fault, (kind, prefix, make) in faults(env, gym_env).items():
        episodes = []
        for i in range(n_fault):
            ep = fault_episode(env, gym_env, prefix_policy, make, prefix, 30_000 + i, rng)
            # The env ended it within the detection time (a dropped pole): nothing to detect.
            if (len(ep[0]) - ep[3]) * env.dt < env.detection:
                ended[fault] = ended.get(fault, 0) + 1
                continue
            episodes.append(ep)
        for name, f in score.items():
            latencies, missed = [], 0
            for ep in episodes:
                flags = f(ep)[ep[3]:]
                hit = np.flatnonzero(flags)
                if hit.size:
                    latencies.append(hit[0] * env.dt)
                else:
                    missed += 1
            rows[name]["faults"][fault] = (missed, len(episodes), latencies)
    return params, report, rows, normal_steps, ended, n_fault, sum(len(t) for t in long_enough)


def print_env(env, params, report, rows, normal_steps, ended, n_fault, fitted_steps):
    print(f"\n### {env.name} (dt {env.dt} s, detection time {env.detection} s)\n")
    held = report.held_out["any"]
    print(f"fitted to {fitted_steps} steps; held-out false alarms {100 * held['rate']:.2f} % "
          f"(95 % interval {100 * held['low']:.2f} to {100 * held['high']:.2f} %); "
          f"reached: {report.reached} {report.message}")
    print(f"constants: tau_s {params.tau_s:.4g}, k2 {params.k2:.4g}, k3 {params.k3:.4g}, "
          f"window {params.window:.4g} s, longest lap {report.longest_cycle:.3g} s, "
          f"recurrence tolerance {report.recurrence['tolerance']:.4g}, "
          f"stride {report.recurrence['stride']}")
    faults_names = list(next(iter(rows.values()))["faults"])
    head = "| detector | false alarms (fresh normal) |"
    for f in faults_names:
        head += f" {f}: missed | median latency |"
    print(head)
    print("|" + " --- |" * (2 + 2 * len(faults_names)))
    for name, row in rows.items():
        line = f"| {name} | {100 * row['fa']:.2f} % |"
        for f in faults_names:
            missed, total, lat = row["faults"][f]
            line += f" {missed}/{total} | {median_text(lat)} |"
        print(line)
    print(f"\n{normal_steps} fresh normal steps; {n_fault} episodes per fault"
          + ("".join(f"; {f}: {n} ended by the env before the fault" for f, n in ended.items())))


def forager_line(trials=40):
    """Fits on the full agent's traces that found all the food and compares with the paper's
    constants on held-out traces."""
    sensors, rewards = [], []
    for trial in range(trials):
        trace, summary = unstuck.run("stasis+cyclic", seed=1, trial=trial, max_steps=30_000)
        if not summary["found_all"]:
            continue
        sensors.append(np.column_stack([trace["lsi"], trace["rsi"], trace["ts"]]))
        rewards.append(np.asarray(trace["taste"], dtype=np.float64))
    half = len(sensors) // 2
    params, report = unstuck.fit_detectors(sensors[:half], rewards[:half], dt=0.1,
                                           detection_time=60.0, false_alarm_rate=BUDGET)
    paper = unstuck.DetectorParams()

    def rate(p):
        flagged = steps = 0
        for x, r in zip(sensors[half:], rewards[half:]):
            s, c, rr = unstuck.detector_levels(p, x, r)
            flagged += int(((s > LEVEL) | (c > LEVEL) | (rr > LEVEL)).sum())
            steps += len(x)
        return flagged / steps, steps

    fitted_rate, steps = rate(params)
    paper_rate, _ = rate(paper)
    print("\n### The forager (stasis+cyclic traces that found all food, seed 1)\n")
    print(f"fitted to {half} traces, judged on {len(sensors) - half} others ({steps} steps): "
          f"fitted {100 * fitted_rate:.2f} %, paper's constants {100 * paper_rate:.2f} % of steps "
          f"flagged (level > 0.5); the fit's own held-out check (its last "
          f"{report.held_out['any']['steps']} steps) {100 * report.held_out['any']['rate']:.2f} %, "
          f"reached: {report.reached} {report.message}")
    print(f"fitted: tau_s {params.tau_s:.4g} (paper {paper.tau_s}), k2 {params.k2:.4g} "
          f"({paper.k2}), k1 {params.k1:.4g} ({paper.k1}), alpha_tau {params.alpha_tau:.4g} "
          f"({paper.alpha_tau}), window {params.window:.4g} ({paper.window}), k3 "
          f"{params.k3:.4g} ({paper.k3}), k4 {params.k4:.4g} ({paper.k4}); recurrence "
          f"tolerance {report.recurrence['tolerance']:.4g} (0.0005), stride "
          f"{report.recurrence['stride']} (20)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", action="append", help="CartPole-v1, MountainCar-v0, HalfCheetah-v5")
    ap.add_argument("--episodes", type=float, default=1.0,
                    help="scale of the episode counts (default 1)")
    ap.add_argument("--forager", action="store_true", help="only the forager line")
    args = ap.parse_args(argv)
    table = envs()
    if not args.forager:
        for name in args.env or list(table):
            if name not in table:
                ap.error(f"--env: expected one of {', '.join(table)}, got {name!r}")
            env = table[name]
            print_env(env, *evaluate(env, args.episodes))
    forager_line()
    return 0


if __name__ == "__main__":
    sys.exit(main())
