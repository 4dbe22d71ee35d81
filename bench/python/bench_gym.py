#!/usr/bin/env python3
"""Env-steps per second of unstuck/Forager-v0's native vector env against Gymnasium's
SyncVectorEnv of the same env and of CartPole-v1, in one run.

    python bench/python/bench_gym.py [--envs 1024] [--repeats 30] [--mode circuit]

Each contender runs `envs` copies, reset with seed 0, stepped with random actions drawn once
(an array of envs x actions, reused: the actions' cost is not the env's): the native vector env
(gymnasium.make_vec(..., vectorization_mode="vector_entry_point"), with copy=True, Gymnasium's
default, and copy=False, views of its arrays), SyncVectorEnv of ForagerEnv (envs Python objects
stepped one after another), and SyncVectorEnv of CartPole-v1 (gymnasium.make_vec(...,
vectorization_mode="sync")); also Gymnasium's own numpy-vectorised CartPole-v1
(vector_entry_point), for scale. A timing is `repeats` batches of `inner` vector steps on one
thread; each batch is timed in CPU time (time.thread_time: the time this thread ran on a core,
which other processes on a shared machine do not inflate) and in wall time. The figures printed
are env-steps per second, envs * inner / time, from the median batch and the best batch.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium
import numpy as np

import unstuck.envs  # noqa: F401  (registers unstuck/Forager-v0)


def timed(env, actions, repeats: int, inner: int) -> dict[str, float]:
    env.reset(seed=0)
    n = env.num_envs
    for _ in range(min(inner, 3)):  # warm up
        env.step(actions)
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.thread_time(), time.perf_counter()
        for _ in range(inner):
            env.step(actions)
        cpu.append(time.thread_time() - c0)
        wall.append(time.perf_counter() - w0)
    cpu.sort()
    wall.sort()
    rate = lambda t: n * inner / t  # noqa: E731
    return {
        "cpu_median": rate(cpu[len(cpu) // 2]),
        "cpu_best": rate(cpu[0]),
        "wall_median": rate(wall[len(wall) // 2]),
        "wall_best": rate(wall[0]),
    }


def random_actions(space, seed: int = 0) -> np.ndarray:
    space.seed(seed)
    return space.sample()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--envs", type=int, default=1024, help="copies (default 1024)")
    ap.add_argument("--repeats", type=int, default=30, help="timed batches (default 30)")
    ap.add_argument("--mode", choices=("circuit", "motors"), default="circuit")
    args = ap.parse_args(argv)
    if args.envs < 1 or args.repeats < 1:
        ap.error("--envs and --repeats must be at least 1")
    n, mode = args.envs, args.mode
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"gymnasium {gymnasium.__version__}, numpy {np.__version__}, load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"# {n} copies, {args.repeats} batches, action_mode={mode}; env-steps per second "
          "(CPU time: median, best | wall time: median, best)")

    rows = []

    def run(name, env, inner):
        r = timed(env, random_actions(env.action_space), args.repeats, inner)
        rows.append((name, r))
        print(f"{name:58s} {r['cpu_median']:12.4g} {r['cpu_best']:12.4g} | "
              f"{r['wall_median']:12.4g} {r['wall_best']:12.4g}", flush=True)
        env.close()

    for copy in (True, False):
        env = gymnasium.make_vec("unstuck/Forager-v0", num_envs=n,
                                 vectorization_mode="vector_entry_point", action_mode=mode,
                                 copy=copy)
        lanes, code = env.unwrapped.lanes, env.unwrapped.code
        run(f"Forager-v0 native vector env ({lanes} lanes, {code}, copy={copy})", env, 50)
    env = gymnasium.make_vec("unstuck/Forager-v0", num_envs=n, vectorization_mode="sync",
                             action_mode=mode)
    run("Forager-v0 SyncVectorEnv", env, 2)
    env = gymnasium.make_vec("CartPole-v1", num_envs=n, vectorization_mode="sync")
    run("CartPole-v1 SyncVectorEnv", env, 2)
    env = gymnasium.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")
    run("CartPole-v1 Gymnasium's vector env (numpy)", env, 50)

    native = rows[0][1]["cpu_median"]
    for name, r in rows[2:4]:
        print(f"# native vector env (copy=True) / {name}: {native / r['cpu_median']:.0f}x "
              "(CPU-time medians)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
