"""unstuck.envs, unstuck/Forager-v0: its registration (the step limit, the conditions of the
condition table), Gymnasium's env checker in both action modes, determinism by seed, the
vector env against single envs step for step (with autoreset), what the observation, reward
and actions mean, the bad arguments, and render_mode="rgb_array"."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import unstuck  # noqa: E402
from unstuck._unstuck import _ForagerEnvs  # noqa: E402
from unstuck.envs import MAX_EPISODE_STEPS, ForagerEnv, ForagerVectorEnv  # noqa: E402

from helpers import bits  # noqa: E402

MODES = ("motors", "circuit")


def make(mode: str, **kwargs) -> ForagerEnv:
    return gym.make("unstuck/Forager-v0", action_mode=mode, **kwargs).unwrapped


def actions(mode: str, rng: np.random.Generator, shape) -> np.ndarray:
    if mode == "motors":  # forward on the whole, turning now and then
        return rng.uniform(0.2, 1.0, shape)
    return rng.uniform(-1.0, 1.0, shape)


@pytest.mark.parametrize("mode", MODES)
def test_check_env(mode):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # not even a warning (an unbounded space, a bad dtype)
        check_env(make(mode))
        check_env(make(mode, render_mode="rgb_array"))


def episode(env, seed, steps, mode, action_seed):
    rng = np.random.default_rng(action_seed)
    obs, info = env.reset(seed=seed)
    out = [(bits(obs), bits(info["pose"]), 0.0, False, False)]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(actions(mode, rng, (2,)))
        out.append((bits(obs), bits(info["pose"]), r, term, trunc, info["stasis"], info["gate"]))
        if term or trunc:
            break
    return out


def same(a, b) -> bool:
    return len(a) == len(b) and all(
        all(np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y for x, y in zip(p, q))
        for p, q in zip(a, b)
    )


@pytest.mark.parametrize("mode", MODES)
def test_same_seed_same_episode(mode):
    a = episode(make(mode), 7, 400, mode, 1)
    b = episode(make(mode), 7, 400, mode, 1)
    assert same(a, b)
    assert not same(a, episode(make(mode), 8, 400, mode, 1))  # another start
    # reset() without a seed: the next episode of the seed, the same in both
    e1, e2 = make(mode), make(mode)
    e1.reset(seed=3)
    e2.reset(seed=3)
    o1, _ = e1.reset()
    o2, _ = e2.reset()
    assert np.array_equal(bits(o1), bits(o2))
    assert not np.array_equal(bits(o1), bits(e1.reset(seed=3)[0]))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("lanes,code", [(0, "native"), (4, "portable"), (8, "portable")])
def test_vector_env_is_single_envs_step_for_step(mode, lanes, code):
    n, steps, max_steps = 11, 140, 60  # 11 copies: a part-filled batch; autoresets at 60 steps
    vec = ForagerVectorEnv(n, action_mode=mode, max_episode_steps=max_steps, lanes=lanes,
                           code=code)
    singles = [ForagerEnv(mode, max_episode_steps=max_steps) for _ in range(n)]
    obs, info = vec.reset(seed=100)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=100 + i)
        assert np.array_equal(bits(obs[i]), bits(o))
        assert np.array_equal(bits(info["pose"][i]), bits(inf["pose"]))
    rng = np.random.default_rng(5)
    ended = np.zeros(n, dtype=bool)
    resets = 0
    for _ in range(steps):
        a = actions(mode, rng, (n, 2))
        obs, rew, term, trunc, info = vec.step(a)
        for i, env in enumerate(singles):
            if ended[i]:  # next-step autoreset: this step starts the next episode
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, inf = env.step(a[i])
            assert np.array_equal(bits(obs[i]), bits(o))
            assert bits(rew[i]) == bits(r) and term[i] == te and trunc[i] == tr
            for key in ("pose", "stasis", "cyclic", "gate"):
                assert np.array_equal(bits(info[key][i]), bits(inf[key])), key
            assert info["patches_left"][i] == inf["patches_left"]
        ended = term | trunc
    assert resets >= n  # every copy went through an autoreset


@pytest.mark.parametrize("mode", MODES)
def test_vector_env_by_make_vec(mode):
    vec = gym.make_vec(
        "unstuck/Forager-v0", num_envs=3, vectorization_mode="vector_entry_point",
        action_mode=mode,
    )
    assert isinstance(vec.unwrapped, ForagerVectorEnv)
    obs, info = vec.reset(seed=1)
    assert obs.shape == (3, 3) and obs.dtype == np.float64
    assert vec.observation_space.contains(obs)
    obs, rew, term, trunc, info = vec.step(vec.action_space.sample())
    assert rew.shape == (3,) and rew.dtype == np.float64
    assert term.dtype == np.bool_ and trunc.dtype == np.bool_
    assert info["pose"].shape == (3, 3) and info["_pose"].all()


def test_vector_env_views_without_copy():
    vec = ForagerVectorEnv(4, copy=False)
    obs0, _ = vec.reset(seed=2)
    obs1, *_ = vec.step(np.zeros((4, 2)))
    assert obs1 is not None and np.shares_memory(obs0, obs1)  # one buffer, overwritten
    copying = ForagerVectorEnv(4)
    a, _ = copying.reset(seed=2)
    b, *_ = copying.step(np.zeros((4, 2)))
    assert not np.shares_memory(a, b)


def test_observation_is_what_the_next_step_senses():
    # Food is eaten in a step exactly when the taste sensor reads 1 at its start: the
    # observation before the step is that reading. And the readings are the field
    # sum p_i / max(d_i^2, r_i^2): inside the bound of the observation space.
    vec = ForagerVectorEnv(64, action_mode="circuit", condition="random",
                           max_episode_steps=20_000)
    obs, _ = vec.reset(seed=11)
    rng = np.random.default_rng(0)
    fed = 0
    for _ in range(3000):
        before = obs
        obs, rew, term, trunc, _ = vec.step(rng.uniform(-1, 1, (64, 2)))
        assert np.array_equal(rew > 0, before[:, 2] == 1.0)
        assert vec.single_observation_space.contains(obs[0])
        fed += int((rew > 0).sum())
    assert fed > 0


def test_all_food_eaten_terminates():
    # The paper's random condition, the policy drawing its currents: episodes that find all
    # four patches end terminated with none left, and each was paid the whole food.
    n = 64
    vec = ForagerVectorEnv(n, action_mode="circuit", condition="random",
                           max_episode_steps=30_000)
    vec.reset(seed=4)
    rng = np.random.default_rng(1)
    paid = np.zeros(n)
    totals = []
    for _ in range(30_000):
        obs, rew, term, trunc, info = vec.step(rng.uniform(-1, 1, (n, 2)))
        paid += rew
        assert (info["patches_left"][term] == 0).all()
        totals += list(paid[term])
        paid[term | trunc] = 0.0
        if len(totals) >= 3:
            break
    assert len(totals) >= 3
    assert np.allclose(totals, totals[0], rtol=0, atol=1e-9)  # the same food every episode


def test_motor_actions_drive_the_body():
    env = make("motors")
    _, info = env.reset(seed=5)
    start = info["pose"]
    _, _, _, _, info = env.step(np.zeros(2))
    assert np.array_equal(info["pose"], start)  # motors off: the body stays put
    _, _, _, _, info = env.step(np.ones(2))
    # both motors at 1: straight ahead at k_v = 9.6 u/s for dt = 0.1 s (unless at a wall)
    assert np.hypot(*(info["pose"][:2] - start[:2])) == pytest.approx(0.96, rel=1e-12)
    assert info["pose"][2] == start[2]


def test_circuit_currents_steer_through_the_gate():
    def path(current, condition):
        env = make("circuit", condition=condition)
        env.reset(seed=9)
        for _ in range(200):
            _, _, _, _, info = env.step(np.array(current))
        return info["pose"]

    # The fixed gate (random: weight 9) lets a current into LMI against RMI's turn the body.
    assert not np.allclose(path([1.0, -1.0], "random"), path([-1.0, 1.0], "random"))
    # Clipped to [-1, 1]: beyond it is the same as at it.
    assert np.array_equal(path([5.0, -5.0], "random"), path([1.0, -1.0], "random"))


@pytest.mark.parametrize(
    "kwargs,error,name",
    [
        ({"action_mode": "wheels"}, ValueError, "action_mode"),
        ({"action_mode": 1}, TypeError, "action_mode"),
        ({"action_mode": "circuit", "condition": "reactive"}, ValueError, "condition"),
        ({"action_mode": "circuit", "condition": "nope"}, ValueError, "condition"),
        ({"action_mode": "motors", "condition": "random"}, ValueError, "condition"),
        ({"action_mode": "circuit", "condition": "levy"}, ValueError, "condition"),
        ({"action_mode": "motors", "condition": "stasis+recurrence"}, ValueError, "condition"),
        ({"max_episode_steps": 0}, ValueError, "max_episode_steps"),
        ({"max_episode_steps": "10"}, TypeError, "max_episode_steps"),
        ({"max_episode_steps": 10, "max_steps": 10}, TypeError, "max_steps"),
        ({"render_mode": "human"}, ValueError, "render_mode"),
    ],
)
def test_bad_arguments(kwargs, error, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(error, match=name):
            ForagerEnv(**kwargs)
        if "render_mode" not in kwargs:  # the vector env's render_mode: its own test below
            with pytest.raises(error, match=name):
                ForagerVectorEnv(2, **kwargs)


def test_bad_vector_arguments_and_actions():
    with pytest.raises(ValueError, match="num_envs"):
        ForagerVectorEnv(0)
    with pytest.raises(TypeError, match="num_envs"):
        ForagerVectorEnv(2.5)
    with pytest.raises(ValueError, match="lanes"):
        ForagerVectorEnv(2, lanes=3)
    with pytest.raises(ValueError, match="code"):
        ForagerVectorEnv(2, code="fast")
    vec = ForagerVectorEnv(3)
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="seed"):
        vec.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seed"):
        vec.reset(seed=-1)
    vec.reset(seed=1)
    with pytest.raises(ValueError, match=r"action: expected shape \(3, 2\)"):
        vec.step(np.zeros((2, 2)))
    with pytest.raises(TypeError, match="action"):
        vec.step(np.array([["a", "b"]] * 3))
    with pytest.raises(ValueError, match="action"):
        vec.step(np.full((3, 2), np.nan))
    env = ForagerEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"action: expected shape \(2,\)"):
        env.step(np.zeros(3))
    with pytest.raises(TypeError, match="seed"):
        env.reset(seed="1")
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"x": 1})
    with pytest.raises(TypeError):
        _ForagerEnvs(2, "motors", "reactive", 10).step(np.zeros((2, 2), dtype=np.float32))


def test_render_rgb_array_draws_the_path():
    env = make("motors", render_mode="rgb_array")
    env.reset(seed=5)
    start = env.render()
    assert start.dtype == np.uint8 and start.ndim == 3 and start.shape[1:] == (480, 3)
    assert start.shape[0] > 200
    for _ in range(60):  # straight ahead: a path of about 58 u
        env.step(np.ones(2))
    drawn = env.render()
    assert drawn.shape == start.shape
    # The path is drawn in the chemotaxis colour (Okabe-Ito blue, 0 114 178).
    blue = np.array([0, 114, 178])
    near = lambda img: int((np.abs(img.astype(int) - blue).sum(axis=2) < 40).sum())  # noqa: E731
    assert near(drawn) > near(start) + 100
    assert ForagerEnv().render() is None


MAZE = unstuck.Scenario.arena("maze", seed=3)


@pytest.mark.parametrize("mode", MODES)
def test_a_scenario_gives_its_world(mode):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(make(mode, scenario=MAZE))
    a = episode(make(mode, scenario=MAZE), 7, 400, mode, 1)
    assert same(a, episode(make(mode, scenario=MAZE), 7, 400, mode, 1))
    # Another arena, another start and path from the same seed and actions.
    assert not same(a, episode(make(mode), 7, 400, mode, 1))
    # The built-in scenario given is the default.
    assert same(episode(make(mode, scenario=unstuck.Scenario.paper()), 7, 400, mode, 1),
                episode(make(mode), 7, 400, mode, 1))


def test_a_scenario_vector_env_is_its_single_envs():
    n, mode = 5, "circuit"
    vec = ForagerVectorEnv(n, action_mode=mode, scenario=MAZE)
    singles = [make(mode, scenario=MAZE) for _ in range(n)]
    obs, _ = vec.reset(seed=40)
    assert all(np.array_equal(bits(obs[i]), bits(e.reset(seed=40 + i)[0]))
               for i, e in enumerate(singles))
    rng = np.random.default_rng(2)
    for _ in range(200):
        a = actions(mode, rng, (n, 2))
        obs, rew, *_ , info = vec.step(a)
        for i, env in enumerate(singles):
            o, r, *_ , inf = env.step(a[i])
            assert np.array_equal(bits(obs[i]), bits(o)) and bits(rew[i]) == bits(r)
            assert np.array_equal(bits(info["pose"][i]), bits(inf["pose"]))


def test_the_spaces_follow_the_scenario():
    env = make("circuit", scenario=unstuck.Scenario.paper().set(
        "conditions.injection_amplitude", 0.5))
    assert np.array_equal(env.action_space.high, [0.5, 0.5])
    assert np.array_equal(env.action_space.low, [-0.5, -0.5])
    wide = make("motors", scenario=unstuck.Scenario.paper().set(
        "food.radius_per_sqrt_size", 10.0))
    assert wide.observation_space.high[0] < make("motors").observation_space.high[0]
    with pytest.raises(TypeError, match="scenario: expected an unstuck.Scenario"):
        ForagerEnv(scenario="maze")
    with pytest.raises(TypeError, match="scenario"):
        ForagerVectorEnv(2, scenario=MAZE.to_toml())


def test_render_draws_the_scenarios_barriers():
    dark = lambda img: int((img.astype(int).sum(axis=2) < 200).sum())  # noqa: E731
    paper = make("motors", render_mode="rgb_array")
    paper.reset(seed=5)
    maze = make("motors", render_mode="rgb_array", scenario=MAZE)
    maze.reset(seed=5)
    assert dark(maze.render()) > dark(paper.render()) + 1000


def test_registered_with_a_step_limit_as_gymnasiums_own():
    spec = gym.spec("unstuck/Forager-v0")
    assert spec.max_episode_steps == MAX_EPISODE_STEPS == 10_000
    assert spec.entry_point == "unstuck.envs:ForagerEnv"
    assert spec.vector_entry_point == "unstuck.envs:ForagerVectorEnv"
    env = gym.make("unstuck/Forager-v0", action_mode="motors")
    assert env.spec.max_episode_steps == 10_000
    assert isinstance(env, gym.wrappers.TimeLimit)
    # Another limit through make: TimeLimit truncates there, and a vector env made with it
    # truncates each copy there too (make_vec passes it on).
    short = gym.make("unstuck/Forager-v0", action_mode="motors", max_episode_steps=30)
    assert short.spec.max_episode_steps == 30
    short.reset(seed=1)
    ends = [short.step(np.zeros(2))[3] for _ in range(30)]
    assert ends == [False] * 29 + [True]
    vec = gym.make_vec("unstuck/Forager-v0", num_envs=2, vectorization_mode="vector_entry_point",
                       action_mode="motors", max_episode_steps=30)
    assert vec.unwrapped.max_episode_steps == 30
    vec.reset(seed=1)
    cut = [vec.step(np.zeros((2, 2)))[3].tolist() for _ in range(30)]
    assert cut == [[False, False]] * 29 + [[True, True]]
    assert gym.make_vec("unstuck/Forager-v0", num_envs=2,
                        vectorization_mode="vector_entry_point").unwrapped.max_episode_steps \
        == 10_000
    # A limit above the registered one is TimeLimit's alone: the env has none of its own.
    long = gym.make("unstuck/Forager-v0", max_episode_steps=20_000)
    assert long.unwrapped.max_episode_steps is None


def test_max_steps_is_a_deprecated_alias():
    with pytest.warns(DeprecationWarning, match="max_episode_steps"):
        env = ForagerEnv("motors", max_steps=5)
    assert env.max_episode_steps == env.max_steps == 5
    env.reset(seed=2)
    assert [env.step(np.zeros(2))[3] for _ in range(5)] == [False] * 4 + [True]
    with pytest.warns(DeprecationWarning):
        vec = ForagerVectorEnv(3, max_steps=7)
    assert vec.max_episode_steps == vec.max_steps == 7


def test_the_conditions_come_from_the_condition_table():
    table = unstuck.conditions()
    injecting = [c["name"] for c in table if c["inject"]]
    assert {"random", "stasis", "stasis+noise", "stasis+cyclic", "stasis+recurrence"} <= set(
        injecting)
    for name in injecting:
        env = make("circuit", condition=name)
        assert env.condition == name
        env.reset(seed=3)
        env.step(np.zeros(2))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(make("circuit", condition="stasis+recurrence"))
    for c in table:
        if not c["inject"]:
            with pytest.raises(ValueError, match="condition"):
                ForagerEnv("circuit", condition=c["name"])
        if not c["deterministic"]:
            with pytest.raises(ValueError, match="condition"):
                ForagerEnv("motors", condition=c["name"])
    # The recurrence detector gates the policy's currents: its gate is not the cycle
    # detector's on the same seed and actions.
    def gates(condition):
        env = ForagerEnv("circuit", condition=condition)
        env.reset(seed=8)
        return [env.step(np.full(2, 0.5))[4]["gate"] for _ in range(3000)]

    assert gates("stasis+recurrence") != gates("stasis+cyclic")


def test_gymnasium_imports_the_module_by_its_module_id():
    # Gymnasium's "module:id" form: a fresh interpreter that has imported nothing of unstuck.
    code = ("import gymnasium as gym, sys\n"
            "assert 'unstuck.envs' not in sys.modules\n"
            "env = gym.make('unstuck.envs:unstuck/Forager-v0')\n"
            "print(type(env.unwrapped).__name__, env.spec.max_episode_steps)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["ForagerEnv", "10000"]


def test_unstuck_gym_is_an_alias_of_envs_and_wrappers():
    import unstuck.envs
    import unstuck.gym
    import unstuck.wrappers

    assert unstuck.gym.ForagerEnv is unstuck.envs.ForagerEnv
    assert unstuck.gym.ForagerVectorEnv is unstuck.envs.ForagerVectorEnv
    assert unstuck.gym.UnstuckWrapper is unstuck.wrappers.UnstuckWrapper
    assert unstuck.gym.UnstuckVectorWrapper is unstuck.wrappers.UnstuckVectorWrapper


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(a, float):
        return np.array_equal(bits(np.asarray(a, dtype=np.float64)),
                              bits(np.asarray(b, dtype=np.float64)))
    return a == b


@pytest.mark.parametrize("mode", MODES)
def test_an_env_pickled_or_deep_copied_mid_episode_continues_bit_for_bit(mode):
    import copy
    import pickle
    # Through gymnasium.make: its wrappers (the step limit, the order and the passive checker)
    # are copied with it.
    env = gym.make("unstuck/Forager-v0", action_mode=mode, max_episode_steps=1500)
    rng = np.random.default_rng(4)
    env.reset(seed=11)
    for _ in range(700):
        env.step(actions(mode, rng, (2,)))
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    moved = 0
    # Past the step limit (truncation) and into the next episode of the same seed.
    for k in range(1200):
        a = actions(mode, rng, (2,))
        want = env.step(a)
        for other in copies:
            assert _same(want, other.step(a)), k
        moved += want[4]["steps"] > 0
        if want[2] or want[3]:
            want = env.reset()
            for other in copies:
                assert _same(want, other.reset())
    assert moved > 0
    # The copies are their own: stepping one leaves the original where it was.
    before = env.unwrapped._envs.state()
    copies[0].step(actions(mode, rng, (2,)))
    assert env.unwrapped._envs.state() == before


@pytest.mark.parametrize("lanes", [4, 8])
def test_a_vector_env_pickled_continues_bit_for_bit_through_autoresets(lanes):
    import pickle
    envs = ForagerVectorEnv(5, "circuit", "stasis+cyclic", max_episode_steps=300, lanes=lanes,
                            code="portable")
    rng = np.random.default_rng(9)
    envs.reset(seed=3)
    for _ in range(250):
        envs.step(actions("circuit", rng, (5, 2)))
    again = pickle.loads(pickle.dumps(envs))
    assert (again.lanes, again.code, again.num_envs) == (envs.lanes, envs.code, 5)
    for k in range(400):  # every env truncates at 300 and autoresets on the next step
        a = actions("circuit", rng, (5, 2))
        assert _same(envs.step(a), again.step(a)), k
    small = ForagerVectorEnv(3, "circuit", lanes=lanes, code="portable")
    with pytest.raises(ValueError, match="a state of 5 envs, expected 3"):
        small._envs.set_state(envs._envs.state())
    with pytest.raises(ValueError, match="shorter"):
        envs._envs.set_state(envs._envs.state()[:800])
