"""unstuck.wrappers: the wrappers on Gymnasium's classic-control environments, Gymnasium's env
checker, determinism under perturbation, and the MountainCar demonstration at a small size."""

from __future__ import annotations

import importlib.util
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import unstuck  # noqa: E402
from unstuck.wrappers import UnstuckVectorWrapper, UnstuckWrapper  # noqa: E402

from conftest import REPO  # noqa: E402
from helpers import bits  # noqa: E402

# Stasis that saturates within a step: the gate opens fully from the second sample on.
STUCK = unstuck.DetectorParams(dt=1.0, tau_s=1e9, k2=1.0, w_max=1.0)


def only_gains(r: float) -> float:
    return max(r, 0.0)


def no_reward(r: float) -> float:  # with STUCK: the gate stays open whatever the env pays
    return 0.0


def rollout(env, seed: int, steps: int, action=None):
    """(observations, actions taken by the env, rewards, infos) of `steps` steps."""
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    record = [(obs, None, 0.0, info)]
    for _ in range(steps):
        a = env.action_space.sample() if action is None else action
        obs, r, term, trunc, info = env.step(a)
        record.append((obs, a, r, info))
        if term or trunc:
            obs, info = env.reset()
            record.append((obs, None, 0.0, info))
    return record


@pytest.mark.parametrize("env_id", ["CartPole-v1", "MountainCar-v0", "Pendulum-v1"])
def test_levels_are_the_banks_on_the_flattened_observations(env_id):
    params = unstuck.DetectorParams(dt=1.0, tau_s=0.05, k2=0.05, k4=0.3, window=3.0,
                                    alpha_tau=0.01)
    env = UnstuckWrapper(gym.make(env_id), params=params, reward=only_gains)
    record = rollout(env, seed=3, steps=400)
    bank = None
    opened = 0
    for obs, action, r, info in record:
        sample = np.asarray(obs, dtype=np.float64).reshape(1, -1)
        if action is None:  # a reset: the first sample of an episode
            bank = unstuck.DetectorBank(1, sample.shape[1], params)
        levels = bank.observe(sample, np.array([only_gains(r)]))
        assert set(info["unstuck"]) == {"stasis", "cyclic", "gate"}
        for key, value in zip(("stasis", "cyclic", "gate"), levels):
            assert isinstance(info["unstuck"][key], float)
            assert bits(info["unstuck"][key]) == bits(value[0]), key
        opened += info["unstuck"]["gate"] > 0
    assert opened > 0  # the detectors did see something on this stream


@pytest.mark.parametrize(
    "env_id", ["CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Pendulum-v1"]
)
def test_wrapped_envs_pass_gymnasiums_env_checker(env_id):
    env = UnstuckWrapper(gym.make(env_id).unwrapped, params=STUCK, reward=no_reward, perturb=1.0, hold=3)
    with warnings.catch_warnings():
        # check_env warns that the env it is given is a wrapper; that is the point here.
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env, skip_render_check=True)


@pytest.mark.parametrize("env_id", ["CartPole-v1", "MountainCarContinuous-v0"])
@pytest.mark.parametrize("hold", [1, 5])
def test_same_seed_same_perturbed_episode(env_id, hold):
    def run(seed):
        env = UnstuckWrapper(gym.make(env_id), params=STUCK, reward=no_reward, perturb=0.5, hold=hold)
        return [(np.asarray(o).tobytes(), info["unstuck"]["gate"])
                for o, _, _, info in rollout(env, seed, 150)]

    assert run(7) == run(7)
    assert run(7) != run(8)


def test_discrete_actions_are_all_random_at_full_gate():
    env = UnstuckWrapper(gym.make("CartPole-v1"), params=STUCK, reward=no_reward, perturb=1.0)
    env.reset(seed=1)
    perturbed = []
    for _ in range(200):
        _, _, term, trunc, info = env.step(0)
        perturbed.append(env.last_perturbed)
        if term or trunc:
            env.reset()
    # The gate is w_max from the second sample of an episode on, so the probability is 1.
    assert sum(perturbed) >= 150


def test_discrete_random_actions_are_uniform_and_follow_the_gate():
    class Record(gym.Wrapper):
        def step(self, action):
            self.actions.append(int(action))
            return self.env.step(action)

    inner = Record(gym.make("MountainCar-v0", max_episode_steps=10_000))
    inner.actions = []
    env = UnstuckWrapper(inner, params=STUCK, reward=no_reward, perturb=1.0)
    env.reset(seed=2)
    for _ in range(3000):
        env.step(1)
    counts = np.bincount(inner.actions[1:], minlength=3)
    # Action 1 comes from the policy (never perturbed: first step) or the draw; 0 and 2 only
    # from the uniform draw, each with probability 1/3.
    assert counts[0] > 800 and counts[2] > 800
    # With perturb = 0.25 the probability at full gate is 0.25.
    inner.actions = []
    env = UnstuckWrapper(inner, params=STUCK, reward=no_reward, perturb=0.25)
    env.reset(seed=2)
    for _ in range(4000):
        env.step(1)
    changed = np.mean(np.asarray(inner.actions[1:]) != 1)
    assert 0.25 * 2 / 3 - 0.03 < changed < 0.25 * 2 / 3 + 0.03


def test_box_perturbation_is_gate_scaled_noise_clipped_to_the_space():
    class Record(gym.Wrapper):
        def step(self, action):
            self.actions.append(np.array(action))
            return self.env.step(action)

    inner = Record(gym.make("Pendulum-v1"))
    inner.actions = []
    env = UnstuckWrapper(inner, params=STUCK, reward=no_reward, perturb=1.0)
    env.reset(seed=4)
    for _ in range(300):
        env.step(np.array([0.0], dtype=np.float32))
    a = np.concatenate(inner.actions[1:])
    low, high = env.action_space.low[0], env.action_space.high[0]
    assert a.min() >= low and a.max() <= high
    # Standard deviation 1 in [-2, 2]: clipped with probability P(|N(0, 1)| > 2) = 0.0455.
    assert 0.01 < np.mean((a == low) | (a == high)) < 0.10
    assert 0.8 < np.std(a) < 1.2  # the gate (w_max = 1) is the noise's standard deviation


def test_closed_gate_leaves_actions_and_episode_unchanged():
    closed = unstuck.DetectorParams(dt=1.0, w_max=0.0)
    plain = rollout(gym.make("MountainCarContinuous-v0"), 5, 200)
    wrapped = rollout(UnstuckWrapper(gym.make("MountainCarContinuous-v0"), params=closed,
                                     perturb=1.0), 5, 200)
    for (o1, _, r1, _), (o2, _, r2, _) in zip(plain, wrapped):
        assert np.array_equal(o1, o2) and r1 == r2


def test_sensors_function_and_its_errors():
    picks = UnstuckWrapper(gym.make("CartPole-v1"), sensors=lambda obs: obs[:2])
    _, info = picks.reset(seed=0)
    assert picks._bank.n_sensors == 2  # the bank watches the two values picked
    calls = iter([[1.0, 2.0], [1.0]])
    shrinking = UnstuckWrapper(gym.make("CartPole-v1"), sensors=lambda obs: next(calls))
    shrinking.reset(seed=0)
    with pytest.raises(ValueError, match=r"^sensors: expected 2 values as in the first observation, got 1$"):
        shrinking.step(0)


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (dict(perturb=-1.0), ValueError, r"^perturb: expected a finite value >= 0"),
        (dict(hold=0), ValueError, r"^hold: expected an integer >= 1, got 0$"),
        (dict(params={"dt": 1.0}), TypeError, r"^params: expected unstuck.DetectorParams, got dict$"),
    ],
)
def test_bad_wrapper_arguments(kwargs, error, message):
    with pytest.raises(error, match=message):
        UnstuckWrapper(gym.make("CartPole-v1"), **kwargs)


def test_unsupported_action_space_is_refused_only_when_perturbing():
    from gymnasium import spaces

    class Multi(gym.Env):
        observation_space = spaces.Box(-1.0, 1.0, (2,))
        action_space = spaces.MultiDiscrete([2, 3])

    UnstuckWrapper(Multi())  # watching only: fine
    with pytest.raises(TypeError, match=r"^perturb: only Box and Discrete .*, got MultiDiscrete$"):
        UnstuckWrapper(Multi(), perturb=1.0)


# ---- The vector wrapper -------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", ["MountainCar-v0", "CartPole-v1"])
def test_vector_levels_are_each_copys_single_wrapper_through_autoresets(env_id):
    params = unstuck.DetectorParams(dt=1.0, tau_s=0.05, k2=0.05, k4=0.3, window=3.0)
    n, steps = 3, 160
    envs = UnstuckVectorWrapper(
        gym.vector.SyncVectorEnv([lambda: gym.make(env_id, max_episode_steps=40)] * n),
        params=params, reward=only_gains)
    _, info = envs.reset(seed=10)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, envs.single_action_space.n, size=(steps, n))
    levels = [info["unstuck"]]
    for a in actions:
        *_, info = envs.step(a)
        levels.append(info["unstuck"])
    for i in range(n):
        env = UnstuckWrapper(gym.make(env_id, max_episode_steps=40), params=params,
                             reward=only_gains)
        _, info = env.reset(seed=10 + i)
        mine = [info["unstuck"]]
        done = False
        for a in actions[:, i]:
            if done:  # NEXT_STEP autoreset: this step resets the copy
                _, info = env.reset()
                done = False
            else:
                _, _, term, trunc, info = env.step(int(a))
                done = term or trunc
            mine.append(info["unstuck"])
        for k, (v, s) in enumerate(zip(levels, mine)):
            for key in ("stasis", "cyclic", "gate"):
                assert bits(v[key][i]) == bits(s[key]), (i, k, key)


def test_vector_perturbation_is_reproducible():
    def run(seed):
        envs = UnstuckVectorWrapper(
            gym.vector.SyncVectorEnv([lambda: gym.make("Pendulum-v1")] * 4),
            params=STUCK, reward=no_reward, perturb=1.0, hold=2)
        obs, _ = envs.reset(seed=seed)
        out, perturbed = [], 0
        for _ in range(60):
            obs, *_ = envs.step(np.zeros((4, 1), dtype=np.float32))
            out.append(obs.copy())
            perturbed += envs.last_perturbed.sum()
        assert perturbed == 4 * 59  # every copy at every step but the first (gate 0 at reset)
        return np.stack(out)

    assert np.array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_vector_partial_reset_restarts_those_copies():
    envs = UnstuckVectorWrapper(
        gym.vector.SyncVectorEnv([lambda: gym.make("CartPole-v1")] * 3,
                                 autoreset_mode=gym.vector.AutoresetMode.DISABLED),
        params=STUCK, reward=no_reward)
    envs.reset(seed=0)
    for _ in range(5):
        envs.step(np.zeros(3, dtype=np.int64))
    _, info = envs.reset(options={"reset_mask": np.array([True, False, False])})
    assert info["unstuck"]["stasis"][0] == 0.0 and info["unstuck"]["stasis"][1] > 0.0
    assert envs._bank.samples.tolist() == [0.0, 6.0, 6.0]


def test_vector_needs_sensors_for_other_observation_spaces():
    from gymnasium import spaces

    class DictObs(gym.Env):
        observation_space = spaces.Dict({"x": spaces.Box(-1.0, 1.0, (1,))})
        action_space = spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            return {"x": np.zeros(1, np.float32)}, {}

        def step(self, action):
            return {"x": np.zeros(1, np.float32)}, 0.0, False, False, {}

    with pytest.raises(TypeError, match=r"^sensors: expected a function of the batched observation"):
        UnstuckVectorWrapper(gym.vector.SyncVectorEnv([DictObs] * 2))
    envs = UnstuckVectorWrapper(gym.vector.SyncVectorEnv([DictObs] * 2),
                                sensors=lambda obs: obs["x"])
    _, info = envs.reset(seed=0)
    assert info["unstuck"]["gate"].shape == (2,)


# ---- The demonstration, small -------------------------------------------------------------------

def load_example():
    spec = importlib.util.spec_from_file_location("mountain_car", REPO / "examples/mountain_car.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("kind", ["discrete", "continuous"])
def test_demonstration_greedy_stays_in_the_valley_and_the_wrapper_escapes(kind):
    demo = load_example()
    episodes, max_steps = 6, 2000
    greedy = demo.run_condition(kind, "greedy", episodes, max_steps, 20)
    wrapped = demo.run_condition(kind, "wrapper, hold 20", episodes, max_steps, 20)
    assert [reached for reached, _ in greedy] == [False] * episodes
    assert all(steps == max_steps for _, steps in greedy)
    assert sum(reached for reached, _ in wrapped) >= episodes - 2
    assert all(steps < max_steps for reached, steps in wrapped if reached)
    assert demo.wilson(0, 100)[1] == pytest.approx(0.037, abs=1e-3)  # the rule of three's kin
