"""The paper's forager as Gymnasium environments: ``unstuck/Forager-v0`` (``import unstuck.gym``
registers it).

`ForagerEnv` is one forager, `ForagerVectorEnv` (``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")``) N of them stepped in one C++ call on the SIMD lanes
of the core's batch step, the GIL released. Both run the built-in paper scenario (the arena of
four food patches, the chemotaxis circuit, the stasis and cycle detectors) unless given another
(``scenario=unstuck.Scenario.arena("maze", seed=3)``, a scenario file's ``Scenario.load``, any
``set``), and give the same bits: copy i of a vector env reset with seed s is a `ForagerEnv`
reset with seed s + i.

Observation (``Box`` of 3 float64, the readings the coming step's circuit senses at the body's
current pose): the concentration at the left and the right chemosensor (>= 0, the paper's
field sum of p_i / d_i^2 over the live patches) and the taste sensor (1 while touching food,
else 0). float64 because the core computes in double: the values are the core's bits, viewed
without conversion or copy by the vector env.

Actions (``action_mode``, a ``Box`` of 2 float64; values outside it are clipped):

- ``"motors"``: the firing rates of the left and right motor, in [0, 1], drive the body in
  place of the circuit's LM and RM (the circuit still runs and the detectors watch it).
- ``"circuit"``: the paper's circuit drives the body and the policy sets the currents injected
  into LMI and RMI, in [-a, a] (a = the scenario's injection amplitude, 1 in the paper's), in
  place of the
  condition's random ones: a learner deciding when and how to perturb. They reach the motors
  through the gated LMI->LM and RMI->RM synapses, so the gate comes from ``condition``:
  ``"random"`` (the default) holds it at the random weight (9); ``"stasis"``,
  ``"stasis+noise"`` and ``"stasis+cyclic"`` open it by the detectors as in the paper.

Reward: the food eaten in the step (the patches' sizes summed; a patch smaller than the
consumed threshold is gone, its rest counted). Terminated: every patch eaten (four in the
paper's arena). Truncated:
``max_steps`` steps taken (or, never seen, a non-finite state). ``info``: ``pose`` (x, y,
heading), ``patches_left``, ``steps`` and the detector levels ``stasis`` (sigma), ``cyclic``
(c) and ``gate`` (the weight of the gated synapses at the next step).

Seeds: ``reset(seed=s)`` starts episode 0 of seed s; ``reset()`` the next episode of the same
seed (a fresh seed from the OS's entropy if none was ever given). An episode's start pose and
random currents come from a stream seeded with derive_seed(s, "gym", episode).
"""

from __future__ import annotations

from typing import Any, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._unstuck import Scenario, _ForagerEnvs, _limits

__all__ = ["ForagerEnv", "ForagerVectorEnv"]

_ACTION_MODES = ("motors", "circuit")
_CONDITION_GATE = ("random", "stasis", "stasis+noise", "stasis+cyclic")
_DEFAULT_MAX_STEPS = 10_000  # 1,000 s of the paper's 0.1 s steps


def _check_options(action_mode: Any, condition: Any, max_steps: Any, render_mode: Any) -> str:
    if not isinstance(action_mode, str):
        raise TypeError(f"action_mode: expected a str, got {type(action_mode).__name__}")
    if action_mode not in _ACTION_MODES:
        raise ValueError(f"action_mode: expected 'motors' or 'circuit', got {action_mode!r}")
    if condition is None:
        condition = "reactive" if action_mode == "motors" else "random"
    if not isinstance(condition, str):
        raise TypeError(f"condition: expected a str, got {type(condition).__name__}")
    if action_mode == "motors" and condition != "reactive":
        raise ValueError(
            f"condition: the motors mode drives the motors itself (condition 'reactive'), got "
            f"{condition!r}"
        )
    if action_mode == "circuit" and condition not in _CONDITION_GATE:
        raise ValueError(
            f"condition: the circuit mode needs a condition that opens the gate of the injected "
            f"currents ({', '.join(_CONDITION_GATE)}), got {condition!r}"
        )
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)):
        raise TypeError(f"max_steps: expected an int, got {type(max_steps).__name__}")
    if max_steps < 1 or max_steps > _limits["max_steps"]:
        raise ValueError(f"max_steps: expected a value in [1, 10**12], got {max_steps}")
    if render_mode is not None and render_mode not in ForagerEnv.metadata["render_modes"]:
        raise ValueError(
            f"render_mode: expected None or one of {ForagerEnv.metadata['render_modes']}, got "
            f"{render_mode!r}"
        )
    return condition


def _scenario_toml(scenario: Any) -> str:
    """The TOML text the native envs read: "" for the built-in paper scenario."""
    if scenario is None:
        return ""
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario: expected an unstuck.Scenario or None, got {type(scenario).__name__}"
        )
    return scenario.to_toml()


def _spaces(envs: _ForagerEnvs, action_mode: str) -> tuple[spaces.Box, spaces.Box]:
    chem_bound = envs.chem_bound
    # A live patch adds at most 1 / radius_per_sqrt_size**2 to a chemosensor's reading.
    observation = spaces.Box(
        low=np.zeros(3), high=np.array([chem_bound, chem_bound, 1.0]), dtype=np.float64
    )
    if action_mode == "motors":
        action = spaces.Box(low=0.0, high=1.0, shape=(2,), dtype=np.float64)
    else:
        a = envs.injection_amplitude
        action = spaces.Box(low=-a, high=a, shape=(2,), dtype=np.float64)
    return observation, action


def _seed_arg(seed: Any, name: str = "seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{name}: expected an int or None, got {type(seed).__name__}")
    if not 0 <= seed < 2**64:
        raise ValueError(f"{name}: expected a value in [0, 2**64), got {seed}")
    return int(seed)


def _fresh_seed() -> int:
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])


def _actions_arg(actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    try:
        a = np.asarray(actions)
    except Exception as e:  # noqa: BLE001 - anything numpy cannot take
        raise TypeError(f"action: expected an array of shape {shape}, got {type(actions).__name__}") from e
    if a.dtype.kind not in "fiu" or a.dtype == np.bool_:
        raise TypeError(f"action: expected real numbers, got dtype {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"action: expected shape {shape}, got {a.shape}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    if not np.isfinite(a).all():
        raise ValueError("action: expected finite values, got NaN or infinity")
    return a


class ForagerEnv(gymnasium.Env):
    """One forager of the paper (see the module's description).

    Args:
        action_mode: ``"motors"`` or ``"circuit"``.
        condition: the gate of the circuit mode (``"random"``, ``"stasis"``,
            ``"stasis+noise"`` or ``"stasis+cyclic"``; default ``"random"``); the motors mode
            takes ``"reactive"`` only (its default).
        max_steps: the step limit that truncates an episode (default 10,000: 1,000 s).
        render_mode: None or ``"rgb_array"``.
        scenario: an `unstuck.Scenario` (default None: the built-in paper scenario).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        action_mode: str = "circuit",
        condition: str | None = None,
        max_steps: int = _DEFAULT_MAX_STEPS,
        render_mode: str | None = None,
        scenario: Scenario | None = None,
    ):
        self.condition = _check_options(action_mode, condition, max_steps, render_mode)
        self.action_mode = action_mode
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self._envs = _ForagerEnvs(
            1, action_mode, self.condition, self.max_steps, scenario_toml=_scenario_toml(scenario)
        )
        self._envs.set_record(render_mode == "rgb_array")
        self._out = self._envs.outputs()
        self.observation_space, self.action_space = _spaces(self._envs, action_mode)
        self._started = False
        self._seeded = False

    def _info(self) -> dict[str, Any]:
        o = self._out
        return {
            "pose": o["pose"][0].copy(),
            "patches_left": int(o["patches_left"][0]),
            "steps": int(o["steps"][0]),
            "stasis": float(o["stasis"][0]),
            "cyclic": float(o["cyclic"][0]),
            "gate": float(o["gate"][0]),
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            seed = _seed_arg(seed)
        if options:
            raise ValueError(f"options: expected None or {{}}, got {options!r}")
        super().reset(seed=seed)
        if seed is not None:
            self._envs.reset(0, seed)
            self._seeded = True
        elif self._seeded:
            self._envs.reset(0, None)
        else:
            self._envs.reset(0, _fresh_seed())
            self._seeded = True
        self._started = True
        return self._out["obs"][0].copy(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("step: call reset() first")
        a = _actions_arg(action, (2,))
        self._envs.step(a.reshape(1, 2))
        o = self._out
        terminated, truncated = bool(o["terminated"][0]), bool(o["truncated"][0])
        if terminated or truncated:
            self._started = False  # the next step would start a new episode: reset() first
        return o["obs"][0].copy(), float(o["reward"][0]), terminated, truncated, self._info()

    def render(self) -> np.ndarray | None:
        """``"rgb_array"``: the arena and this episode's path, drawn by the figures' renderer
        (Cairo) 480 pixels wide: an (H, 480, 3) uint8 array. None without a render mode."""
        if self.render_mode is None:
            return None
        return self._envs.render(480)


class ForagerVectorEnv(VectorEnv):
    """``num_envs`` foragers stepped together in one C++ call (see the module's description).

    Autoreset: Gymnasium's next-step mode (``AutoresetMode.NEXT_STEP``): the step after the one
    that ended a copy's episode starts its next episode (the action is ignored, reward 0).
    ``reset(seed=s)`` seeds copy i with s + i (as ``SyncVectorEnv`` does), or with ``seed[i]``
    for a list of seeds. ``info`` holds arrays of ``num_envs`` rows (``pose``, ``patches_left``,
    ``steps``, ``stasis``, ``cyclic``, ``gate``), each with its ``_name`` mask, all true.

    Args:
        num_envs: the number of copies (>= 1).
        action_mode, condition, max_steps: as for `ForagerEnv`.
        copy: True (default, as Gymnasium's vector envs): return copies of the observations
            and the other arrays. False: return views of the arrays the next step overwrites
            (no copy at all).
        lanes: 0 (default: 8 with AVX-512, else 4 with AVX2, else the portable 8), 4 or 8.
        code: ``"native"`` (default) or ``"portable"`` (the lane code compiled for no
            particular instruction set; same bits).
        scenario: as for `ForagerEnv`.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        action_mode: str = "circuit",
        condition: str | None = None,
        max_steps: int = _DEFAULT_MAX_STEPS,
        render_mode: str | None = None,
        copy: bool = True,
        lanes: int = 0,
        code: str = "native",
        scenario: Scenario | None = None,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs: expected an int, got {type(num_envs).__name__}")
        if num_envs < 1 or num_envs > _limits["lanes"]:
            raise ValueError(
                f"num_envs: expected a value in [1, {_limits['lanes']}], got {num_envs}")
        if render_mode is not None:
            raise ValueError(f"render_mode: the vector env does not render, got {render_mode!r}")
        self.condition = _check_options(action_mode, condition, max_steps, None)
        if not isinstance(copy, bool):
            raise TypeError(f"copy: expected a bool, got {type(copy).__name__}")
        if isinstance(lanes, bool) or not isinstance(lanes, (int, np.integer)):
            raise TypeError(f"lanes: expected an int, got {type(lanes).__name__}")
        if not isinstance(code, str):
            raise TypeError(f"code: expected a str, got {type(code).__name__}")
        self.num_envs = int(num_envs)
        self.action_mode = action_mode
        self.max_steps = int(max_steps)
        self.render_mode = None
        self.copy = copy
        self._envs = _ForagerEnvs(
            self.num_envs,
            action_mode,
            self.condition,
            self.max_steps,
            int(lanes),
            code,
            _scenario_toml(scenario),
        )
        self.lanes, self.code = self._envs.lanes, self._envs.code
        self._out = self._envs.outputs()
        self.single_observation_space, self.single_action_space = _spaces(
            self._envs, action_mode
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._true = np.ones(self.num_envs, dtype=bool)
        self._true.flags.writeable = False
        self._started = False
        self._seeded = False

    def _get(self, name: str) -> np.ndarray:
        a = self._out[name]
        return a.copy() if self.copy else a

    def _info(self) -> dict[str, Any]:
        info: dict[str, Any] = {}
        for name in ("pose", "patches_left", "steps", "stasis", "cyclic", "gate"):
            info[name] = self._get(name)
            info["_" + name] = self._true
        return info

    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if options:
            raise ValueError(f"options: expected None or {{}}, got {options!r}")
        n = self.num_envs
        if seed is None:
            if not self._seeded:
                base = _fresh_seed() % (2**64 - n)
                seeds: list[int | None] = [base + i for i in range(n)]
            else:
                seeds = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            s = _seed_arg(seed)
            if s + n > 2**64:
                raise ValueError(f"seed: expected seed + num_envs <= 2**64, got {seed}")
            seeds = [s + i for i in range(n)]
        else:
            if isinstance(seed, (str, bytes)) or not hasattr(seed, "__len__"):
                raise TypeError(f"seed: expected an int, a sequence of ints or None, got {type(seed).__name__}")
            if len(seed) != n:
                raise ValueError(f"seed: expected {n} seeds (one per env), got {len(seed)}")
            seeds = [None if s is None else _seed_arg(s, f"seed[{i}]") for i, s in enumerate(seed)]
        if seed is not None:
            super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        for i, s in enumerate(seeds):
            self._envs.reset(i, s)
        self._seeded = True
        self._started = True
        return self._get("obs"), self._info()

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("step: call reset() first")
        self._envs.step(_actions_arg(actions, (self.num_envs, 2)))
        return (
            self._get("obs"),
            self._get("reward"),
            self._get("terminated"),
            self._get("truncated"),
            self._info(),
        )
