"""UnstuckWrapper(fit=...): the detectors fitted to the wrapped env's own normal running, from a
recording or from warm-up steps the wrapper records itself; the fitted constants are those of
unstuck.fit_detectors on the same samples, and a stream that stops after the warm-up is flagged
within the detection time."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium import spaces  # noqa: E402

import unstuck  # noqa: E402
from unstuck.wrappers import UnstuckWrapper  # noqa: E402

DT = 0.1
DETECTION = 20.0
OPTIONS = {"dt": DT, "detection_time": DETECTION}


class Drifter(gymnasium.Env):
    """Two watched values that wander (a random walk) for `moving` steps of each episode, then
    stand still; episodes last `length` steps."""

    observation_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
    action_space = spaces.Discrete(2)

    def __init__(self, moving=10**9, length=400):
        self.moving, self.length = moving, length

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.k, self.x = 0, np.zeros(2)
        return self.x.copy(), {}

    def step(self, action):
        self.k += 1
        if self.k < self.moving:
            self.x = self.x + 0.05 * self.np_random.standard_normal(2)
        return self.x.copy(), 0.0, False, self.k >= self.length, {}


def fields(params):
    names = ["dt", "k1", "k2", "tau_s", "alpha_tau", "k3", "k4", "window", "w_max", "tau_sigma"]
    return [getattr(params, n) for n in names]


def test_a_recording_gives_the_fit_of_that_recording():
    rng = np.random.default_rng(3)
    normal = np.cumsum(0.05 * rng.standard_normal((4000, 2)), axis=0)
    env = UnstuckWrapper(Drifter(), fit=normal, fit_options=OPTIONS)
    expected, _ = unstuck.fit_detectors(normal, **OPTIONS)
    assert fields(env.params) == fields(expected)
    assert env.fit_report is not None
    _, info = env.reset(seed=0)
    assert "warm_up_left" not in info["unstuck"]


def test_warm_up_records_each_episode_then_fits_on_what_it_saw():
    warm_up = 1200  # three episodes of 400 observations (the reset's and 399 steps')
    env = UnstuckWrapper(Drifter(length=399), fit=warm_up, fit_options=OPTIONS)
    seen, left = [], []
    obs, info = env.reset(seed=5)
    episode = [obs]
    left.append(info["unstuck"]["warm_up_left"])
    while env.fit_report is None:
        obs, _, _, truncated, info = env.step(0)
        episode.append(obs)
        left.append(info["unstuck"]["warm_up_left"])
        assert not env.last_perturbed
        if truncated and env.fit_report is None:
            seen.append(np.stack(episode))
            obs, info = env.reset()
            episode = [obs]
            left.append(info["unstuck"]["warm_up_left"])
    seen.append(np.stack(episode))
    assert left == list(range(warm_up - 1, -1, -1))
    assert [len(r) for r in seen] == [400, 400, 400]
    expected, _ = unstuck.fit_detectors(seen, **OPTIONS)
    assert fields(env.params) == fields(expected)


def test_after_the_warm_up_a_stream_that_stops_is_flagged_within_the_detection_time():
    # The episode moves for 3,000 steps (the warm-up records 2,000 of them), then stands still.
    env = UnstuckWrapper(Drifter(moving=3000, length=10**6), fit=2000, fit_options=OPTIONS)
    env.reset(seed=11)
    flagged_while_moving, stopped_flagged_at = 0, None
    for k in range(1, 3000 + int(2 * DETECTION / DT)):
        _, _, _, _, info = env.step(0)
        if k <= 2000:
            continue
        level = max(info["unstuck"]["stasis"], info["unstuck"]["cyclic"])
        if k < 3000:
            flagged_while_moving += level > 0.5
        elif level > 0.5 and stopped_flagged_at is None:
            stopped_flagged_at = k
    assert flagged_while_moving <= 0.05 * 999  # within a loose multiple of the 1 % budget
    assert stopped_flagged_at is not None
    assert (stopped_flagged_at - 3000) * DT <= DETECTION


def test_bad_fit_arguments_name_the_argument():
    with pytest.raises(ValueError, match="^fit: give either params or fit"):
        UnstuckWrapper(Drifter(), params=unstuck.DetectorParams(), fit=100, fit_options=OPTIONS)
    with pytest.raises(TypeError, match="^fit_options"):
        UnstuckWrapper(Drifter(), fit=100)
    with pytest.raises(ValueError, match="^fit_options: missing detection_time"):
        UnstuckWrapper(Drifter(), fit=100, fit_options={"dt": DT})
    with pytest.raises(ValueError, match="^fit_options: given without fit"):
        UnstuckWrapper(Drifter(), fit_options=OPTIONS)
    with pytest.raises(TypeError, match="^fit: expected a recording"):
        UnstuckWrapper(Drifter(), fit=True, fit_options=OPTIONS)
    with pytest.raises(ValueError, match="^fit: expected at least 2"):
        UnstuckWrapper(Drifter(), fit=1, fit_options=OPTIONS)
