"""Gymnasium wrappers that watch any environment with unstuck's detectors.

`UnstuckWrapper` adds ``info["unstuck"] = {"stasis", "cyclic", "gate"}`` to every ``reset`` and
``step`` of one environment, and can perturb the agent's actions by the gate: the paper's gated
random injection, on any action space that is a ``Box`` or ``Discrete``. `UnstuckVectorWrapper`
does the same for a vector environment with one `unstuck.DetectorBank` over all its copies.

The paper's forager as an environment is `unstuck.envs` (``unstuck/Forager-v0``).

Needs Gymnasium (``pip install "unstuck[gym]"``); ``import unstuck`` alone does not.

The order within one step: the action is perturbed by the gate of the last observation, the
environment steps, then the detectors observe the new observation and the step's reward.
Before the first sample of an episode (at reset) the gate is 0, so the first action is never
perturbed.

Perturbation (``perturb`` = p > 0):

- ``Box`` actions: ``clip(a + p * gate * N(0, 1), low, high)``, one normal draw per action
  element. The gate is the noise's standard deviation in the action's units, so choose
  ``w_max`` (its largest value) in those units.
- ``Discrete`` actions: with probability ``min(1, p * gate / w_max)`` the action is replaced by
  one drawn uniformly from the space.

The draws come from the environment's own generator (``env.np_random``, seeded by
``reset(seed=...)``), so a seed reproduces the perturbed episode exactly. The vector wrapper
has a generator of its own, seeded by its ``reset(seed=...)``.
"""

from __future__ import annotations

from typing import Any, Callable

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv, VectorWrapper
from gymnasium.utils import seeding

from ._gymnasium import AutoresetMode, autoreset_mode
from ._unstuck import DetectorBank, DetectorParams

__all__ = ["UnstuckWrapper", "UnstuckVectorWrapper"]

Sensors = Callable[[Any], Any]
RewardMap = Callable[[float], float]


def _perturb_amount(perturb: float | bool) -> float:
    amount = float(perturb)
    if not np.isfinite(amount) or amount < 0.0:
        raise ValueError(f"perturb: expected a finite value >= 0 (or a bool), got {perturb!r}")
    return amount


def _check_perturbable(space: spaces.Space, amount: float) -> None:
    if amount > 0.0 and not isinstance(space, (spaces.Box, spaces.Discrete)):
        raise TypeError(
            "perturb: only Box and Discrete action spaces can be perturbed, got "
            f"{type(space).__name__}"
        )


def _hold_steps(hold: int) -> int:
    if isinstance(hold, bool) or not isinstance(hold, (int, np.integer)) or hold < 1:
        raise ValueError(f"hold: expected an integer >= 1, got {hold!r}")
    return int(hold)


def _levels(stasis: float, cyclic: float, gate: float) -> dict[str, float]:
    return {"stasis": float(stasis), "cyclic": float(cyclic), "gate": float(gate)}


class UnstuckWrapper(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """Watches one environment with the stasis and cycle detectors; optionally perturbs actions.

    Args:
        env: any Gymnasium environment.
        sensors: maps an observation to the values the detectors watch (anything
            ``numpy.asarray`` turns into numbers; flattened, as float64). Default: the
            observation flattened by ``gymnasium.spaces.flatten``.
        params: the detectors' constants (`unstuck.DetectorParams`); their units are the env's:
            ``dt`` is the duration of one step, ``tau_s`` a rate of change of the watched values
            per unit of time. Default: ``DetectorParams()`` (the forager's, dt = 0.1).
        perturb: 0 or False (default): watch only. p > 0 (True = 1): perturb actions by the
            gate (see the module's description).
        reward: maps the env's reward of a step to the reward the detectors see (any non-zero
            value resets the stasis level). Default: the env's reward. Environments that pay a
            constant cost per step (MountainCar's -1) need it mapped away, e.g.
            ``reward=lambda r: max(r, 0.0)``, or stasis never builds up.
        hold: steps a perturbation lasts once drawn (default 1: a new draw every step). The
            paper's random current goes into integrating motor neurons, so the motion it causes
            persists; holding a random action (or a noise sample, scaled by the current gate)
            for several steps is the analogue for an environment without such neurons.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        sensors: Sensors | None = None,
        params: DetectorParams | None = None,
        perturb: float | bool = False,
        reward: RewardMap | None = None,
        hold: int = 1,
    ):
        gymnasium.utils.RecordConstructorArgs.__init__(
            self, sensors=sensors, params=params, perturb=perturb, reward=reward, hold=hold
        )
        gymnasium.Wrapper.__init__(self, env)
        self._sensors = sensors
        self._params = params if params is not None else DetectorParams()
        if not isinstance(self._params, DetectorParams):
            raise TypeError(
                f"params: expected unstuck.DetectorParams, got {type(self._params).__name__}"
            )
        self._perturb = _perturb_amount(perturb)
        _check_perturbable(env.action_space, self._perturb)
        self._reward = reward
        self._hold = _hold_steps(hold)
        self._held: Any = None  # the perturbation being held, and for how many more steps
        self._held_for = 0
        self._bank: DetectorBank | None = None
        self._sample: np.ndarray | None = None
        self._reward_buf = np.zeros(1)
        self._out = (np.zeros(1), np.zeros(1), np.zeros(1))
        self._gate = 0.0
        self.last_perturbed = False  #: whether the last step's action was changed

    @property
    def params(self) -> DetectorParams:
        return self._params

    def _watch(self, obs: Any) -> np.ndarray:
        if self._sensors is None:
            values = spaces.flatten(self.env.observation_space, obs)
        else:
            values = self._sensors(obs)
        sample = np.asarray(values, dtype=np.float64).reshape(-1)
        if self._sample is None or sample.size != self._sample.size:
            if self._sample is not None:
                raise ValueError(
                    f"sensors: expected {self._sample.size} values as in the first observation, "
                    f"got {sample.size}"
                )
            if sample.size == 0:
                raise ValueError("sensors: expected at least one value, got none")
            self._sample = np.zeros((1, sample.size))
            self._bank = DetectorBank(1, sample.size, self._params)
        self._sample[0] = sample
        return self._sample

    def _observe(self, obs: Any, reward: float) -> dict[str, float]:
        sample = self._watch(obs)
        self._reward_buf[0] = reward
        stasis, cyclic, gate = self._bank.observe(sample, self._reward_buf, out=self._out)
        self._gate = float(gate[0])
        return _levels(stasis[0], cyclic[0], gate[0])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        if self._bank is not None:
            self._bank.reset()
        self._held_for = 0
        info = dict(info)
        info["unstuck"] = self._observe(obs, 0.0)
        return obs, info

    def _perturbed(self, action: Any) -> Any:
        self.last_perturbed = False
        if self._perturb == 0.0 or self._gate <= 0.0:
            self._held_for = 0
            return action
        space = self.env.action_space
        rng = self.np_random
        if isinstance(space, spaces.Box):
            if self._held_for == 0:
                self._held, self._held_for = rng.standard_normal(space.shape), self._hold
            self._held_for -= 1
            a = np.asarray(action, dtype=space.dtype)
            self.last_perturbed = True
            noise = self._held * (self._perturb * self._gate)
            return np.clip(a + noise, space.low, space.high).astype(space.dtype)
        if self._held_for == 0:
            p = min(1.0, self._perturb * self._gate / self._params.w_max)
            if not rng.random() < p:
                return action
            self._held, self._held_for = space.start + rng.integers(space.n), self._hold
        self._held_for -= 1
        self.last_perturbed = True
        return self._held

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(self._perturbed(action))
        seen = float(reward) if self._reward is None else float(self._reward(float(reward)))
        info = dict(info)
        info["unstuck"] = self._observe(obs, seen)
        return obs, reward, terminated, truncated, info


class UnstuckVectorWrapper(VectorWrapper):
    """`UnstuckWrapper` for a vector environment: one `DetectorBank` over all its copies.

    ``info["unstuck"]`` holds three float64 arrays of shape (num_envs,). Copies that the vector
    environment autoresets (NEXT_STEP or SAME_STEP mode) have their detectors reset, so that the
    reset observation is their first sample. After ``reset(options={"reset_mask": m})`` (the
    DISABLED mode's partial reset) the copies in m restart at their next step's observation:
    the others have no new sample at that reset for the bank to observe.

    Args:
        env: a Gymnasium vector environment.
        sensors: maps the batched observation to an array of shape (num_envs, n) (or anything
            that reshapes to it). Default: each copy's observation flattened, for a Box
            observation space; other spaces need a sensors function.
        params, perturb, reward, hold: as for `UnstuckWrapper` (``reward`` maps one copy's
            reward).
    """

    def __init__(
        self,
        env: VectorEnv,
        sensors: Sensors | None = None,
        params: DetectorParams | None = None,
        perturb: float | bool = False,
        reward: RewardMap | None = None,
        hold: int = 1,
    ):
        super().__init__(env)
        self._sensors = sensors
        if sensors is None and not isinstance(env.single_observation_space, spaces.Box):
            raise TypeError(
                "sensors: expected a function of the batched observation for a "
                f"{type(env.single_observation_space).__name__} observation space (the default "
                "flattens Box observations only)"
            )
        self._params = params if params is not None else DetectorParams()
        if not isinstance(self._params, DetectorParams):
            raise TypeError(
                f"params: expected unstuck.DetectorParams, got {type(self._params).__name__}"
            )
        self._perturb = _perturb_amount(perturb)
        _check_perturbable(env.single_action_space, self._perturb)
        self._reward = np.vectorize(reward, otypes=[np.float64]) if reward is not None else None
        self._hold = _hold_steps(hold)
        self._mode = autoreset_mode(env.metadata)
        n = env.num_envs
        self._bank: DetectorBank | None = None
        self._gate = np.zeros(n)
        self._done = np.zeros(n, dtype=bool)  # copies that ended at the last step
        self._pending = np.zeros(n, dtype=bool)  # copies reset by a partial reset
        self._held_for = np.zeros(n, dtype=np.int64)  # steps the held perturbation has left
        self._held: np.ndarray | None = None
        self._rng, _ = seeding.np_random()
        self.last_perturbed = np.zeros(n, dtype=bool)

    @property
    def params(self) -> DetectorParams:
        return self._params

    def _watch(self, obs: Any) -> np.ndarray:
        n = self.num_envs
        values = obs if self._sensors is None else self._sensors(obs)
        sample = np.ascontiguousarray(np.asarray(values, dtype=np.float64).reshape(n, -1))
        if self._bank is None:
            if sample.shape[1] == 0:
                raise ValueError("sensors: expected at least one value per copy, got none")
            self._bank = DetectorBank(n, sample.shape[1], self._params)
        elif sample.shape[1] != self._bank.n_sensors:
            raise ValueError(
                f"sensors: expected {self._bank.n_sensors} values per copy as in the first "
                f"observation, got {sample.shape[1]}"
            )
        return sample

    def _observe(self, obs: Any, reward: np.ndarray, fresh: np.ndarray | None) -> dict:
        sample = self._watch(obs)
        if fresh is not None and fresh.any():
            self._bank.reset(fresh)
        stasis, cyclic, gate = self._bank.observe(sample, reward)
        self._gate = gate
        return {"stasis": stasis, "cyclic": cyclic, "gate": gate}

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        # Read before the vector env's reset, which may take the mask out of the options.
        mask = None if options is None else options.get("reset_mask")
        obs, info = self.env.reset(seed=seed, options=options)
        if isinstance(seed, int):
            self._rng, _ = seeding.np_random(seed)
        elif seed is not None:
            self._rng = np.random.default_rng(np.random.SeedSequence([int(x) for x in seed]))
        n = self.num_envs
        info = dict(info)
        self._done = np.zeros(n, dtype=bool)
        self._held_for[:] = 0
        if mask is None:
            if self._bank is not None:
                self._bank.reset()
            self._pending = np.zeros(n, dtype=bool)
            info["unstuck"] = self._observe(obs, np.zeros(n), None)
            return obs, info
        # A partial reset: the other copies have seen no new sample, so the bank cannot observe
        # this one; the reset copies start afresh and take their first sample at the next step.
        mask = np.asarray(mask, dtype=bool)
        if self._bank is None:
            self._watch(obs)
        self._bank.reset(mask)
        self._pending = mask.copy()
        self._gate = np.where(mask, 0.0, self._gate)
        info["unstuck"] = {
            "stasis": self._bank.stasis,
            "cyclic": self._bank.cyclic,
            "gate": self._gate.copy(),
        }
        return obs, info

    def _perturbed(self, actions: Any) -> Any:
        n = self.num_envs
        live = (self._gate > 0.0) & ~self._done  # a copy being autoreset ignores its action
        self._held_for[~live] = 0
        self.last_perturbed = np.zeros(n, dtype=bool)
        if self._perturb == 0.0 or not live.any():
            return actions
        space = self.env.single_action_space
        new = live & (self._held_for == 0)
        if isinstance(space, spaces.Box):
            a = np.array(actions, dtype=space.dtype, copy=True)
            if self._held is None:
                self._held = np.zeros(a.shape)
            draw = self._rng.standard_normal(a.shape)  # one draw per copy, used where new
            self._held[new] = draw[new]
            self._held_for[new] = self._hold
            scale = (self._perturb * self._gate).reshape((n,) + (1,) * len(space.shape))
            a = np.where(live.reshape(scale.shape), a + self._held * scale, a)
            self._held_for[live] -= 1
            self.last_perturbed = live
            return np.clip(a, space.low, space.high).astype(space.dtype)
        a = np.array(actions, copy=True)
        if self._held is None:
            self._held = np.zeros(n, dtype=a.dtype)
        p = np.minimum(1.0, self._perturb * self._gate / self._params.w_max)
        chosen = new & (self._rng.random(n) < p)
        drawn = space.start + self._rng.integers(space.n, size=n)
        self._held[chosen] = drawn[chosen]
        self._held_for[chosen] = self._hold
        holding = live & (self._held_for > 0)
        a[holding] = self._held[holding]
        self._held_for[holding] -= 1
        self.last_perturbed = holding
        return a

    def step(self, actions: Any):
        obs, reward, terminated, truncated, info = self.env.step(self._perturbed(actions))
        r = np.asarray(reward, dtype=np.float64)
        seen = np.ascontiguousarray(r if self._reward is None else self._reward(r))
        done = np.asarray(terminated) | np.asarray(truncated)
        fresh = self._pending.copy()
        if self._mode == AutoresetMode.NEXT_STEP:
            fresh |= self._done  # these copies were reset by this step
        elif self._mode == AutoresetMode.SAME_STEP:
            fresh |= done  # these copies' observation is already the next episode's first
        info = dict(info)
        info["unstuck"] = self._observe(obs, seen, fresh)
        self._done = done
        self._pending[:] = False
        return obs, reward, terminated, truncated, info

