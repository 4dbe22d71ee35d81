"""The paper's forager as Gymnasium environments: ``unstuck/Forager-v0``.

Importing this module (or `unstuck.gym`) registers it, as Gymnasium registers its own envs:
``entry_point`` and ``vector_entry_point`` naming the classes below, and ``max_episode_steps``
= `MAX_EPISODE_STEPS` (10,000 steps, 1,000 s of the paper's 0.1 s steps), so that
``gymnasium.make`` adds its ``TimeLimit`` wrapper, ``env.spec.max_episode_steps`` is the limit
and ``gymnasium.make(..., max_episode_steps=N)`` sets another. Without an import first,
``gymnasium.make("unstuck.envs:unstuck/Forager-v0")`` imports it (Gymnasium's "module:id"
form; Gymnasium 1.x reads no package entry points).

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
  place of the condition's random ones: a learner deciding when and how to perturb. They reach the motors
  through the gated LMI->LM and RMI->RM synapses, so the gate comes from ``condition``, any
  row of the condition table that injects currents (``unstuck.conditions()``, its ``inject``
  flag): ``"random"`` (the default) holds it at the random weight (9); ``"stasis"``,
  ``"stasis+noise"``, ``"stasis+cyclic"`` and ``"stasis+recurrence"`` open it by the detectors
  as in the paper; ``"reward-timeout"`` by its timeout.

Reward: the food eaten in the step (the patches' sizes summed; a patch smaller than the
consumed threshold is gone, its rest counted). Terminated: every patch eaten (four in the
paper's arena), or a numerical fault (a non-finite state: ``info["fault_step"]`` is its
step, -1 otherwise). Truncated: the step limit reached (``TimeLimit``'s, or the env's own
``max_episode_steps``: always the vector env's). ``info``: ``pose`` (x, y, heading),
``patches_left``, ``steps``, the detector levels ``stasis`` (sigma), ``cyclic`` (c) and
``gate`` (the weight of the gated synapses at the next step), and ``fault_step``.

Seeds: ``reset(seed=s)`` starts episode 0 of seed s; ``reset()`` the next episode of the same
seed (a fresh seed from the OS's entropy if none was ever given). An episode's start pose and
random currents come from a stream seeded with derive_seed(s, "gym", episode).
"""

from __future__ import annotations

import warnings
from typing import Any, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

from ._gymnasium import AutoresetMode
from ._unstuck import Scenario, _ForagerEnvs, _limits
from .simulation import conditions as _condition_table

__all__ = ["ForagerEnv", "ForagerVectorEnv", "register_envs"]

_ACTION_MODES = ("motors", "circuit")
MAX_EPISODE_STEPS = 10_000  #: the registered step limit: 1,000 s of the paper's 0.1 s steps
_NO_LIMIT = _limits["max_steps"]  # the native envs' step limit for "none" (10**12 steps)


def _mode_conditions(action_mode: str) -> list[str]:
    """The condition table's rows an action mode runs: the circuit mode replaces a condition's
    injected currents (its ``inject`` flag), the motors mode drives the motors of a condition
    with no draws and a closed gate (``deterministic``: the reactive agent)."""
    key = "inject" if action_mode == "circuit" else "deterministic"
    return [row["name"] for row in _condition_table() if row[key]]


def _max_episode_steps(max_episode_steps: Any, max_steps: Any, default: int | None) -> int | None:
    """The step limit from ``max_episode_steps``, or from its deprecated alias ``max_steps``
    (an error names the one given)."""
    name = "max_episode_steps"
    if max_steps is not None:
        warnings.warn(
            "max_steps is deprecated: use max_episode_steps (the name gymnasium.make and "
            "env.spec use)", DeprecationWarning, stacklevel=3,
        )
        if max_episode_steps is not None:
            raise TypeError("max_steps: give max_episode_steps or its alias max_steps, not both")
        name, max_episode_steps = "max_steps", max_steps
    if max_episode_steps is None:
        return default
    if isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, (int, np.integer)):
        raise TypeError(f"{name}: expected an int, got {type(max_episode_steps).__name__}")
    if max_episode_steps < 1 or max_episode_steps > _limits["max_steps"]:
        raise ValueError(f"{name}: expected a value in [1, 10**12], got {max_episode_steps}")
    return int(max_episode_steps)


def _check_options(action_mode: Any, condition: Any, render_mode: Any) -> str:
    if not isinstance(action_mode, str):
        raise TypeError(f"action_mode: expected a str, got {type(action_mode).__name__}")
    if action_mode not in _ACTION_MODES:
        raise ValueError(f"action_mode: expected 'motors' or 'circuit', got {action_mode!r}")
    if condition is None:
        condition = "reactive" if action_mode == "motors" else "random"
    if not isinstance(condition, str):
        raise TypeError(f"condition: expected a str, got {type(condition).__name__}")
    allowed = _mode_conditions(action_mode)
    if condition not in allowed:
        why = (
            "the motors mode drives the motors itself, so it takes a condition with no draws "
            "and a closed gate" if action_mode == "motors" else
            "the circuit mode sets the injected currents, so it takes a condition that "
            "injects them"
        )
        raise ValueError(f"condition: {why} ({', '.join(allowed)}), got {condition!r}")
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


def _native_envs(args: tuple, record: bool) -> _ForagerEnvs:
    envs = _ForagerEnvs(*args)
    envs.set_record(record)
    return envs


# Pickle and copy.deepcopy: the Python attributes as they are (spaces, the np_random generator,
# the flags), the native envs as the arguments they were made with and their whole state, so a
# copy continues bit for bit.
def _envs_getstate(env: Any) -> dict[str, Any]:
    state = env.__dict__.copy()
    native = state.pop("_envs")
    state.pop("_out")
    state["_native_state"] = native.state()
    return state


def _envs_setstate(env: Any, state: dict[str, Any], record: bool) -> None:
    state = dict(state)
    words = state.pop("_native_state")
    env.__dict__.update(state)
    env._envs = _native_envs(env._native_args, record)
    env._envs.set_state(words)
    env._out = env._envs.outputs()
    if getattr(env, "_true", None) is not None and env._true.flags.writeable:
        env._true.flags.writeable = False


class ForagerEnv(gymnasium.Env):
    """One forager of the paper (see the module's description).

    Args:
        action_mode: ``"motors"`` or ``"circuit"``.
        condition: the gate of the circuit mode (``"random"``, ``"stasis"``,
            ``"stasis+noise"`` or ``"stasis+cyclic"``; default ``"random"``); the motors mode
            takes ``"reactive"`` only (its default).
        max_episode_steps: a step limit of the env's own that truncates an episode (default
            None: none). ``gymnasium.make`` adds Gymnasium's ``TimeLimit`` wrapper instead, as
            for Gymnasium's own envs: at ``env.spec.max_episode_steps``, the registered
            ``MAX_EPISODE_STEPS`` (10,000 steps, 1,000 s) unless ``gymnasium.make(...,
            max_episode_steps=N)`` gives another.
        render_mode: None or ``"rgb_array"``.
        scenario: an `unstuck.Scenario` (default None: the built-in paper scenario).
        max_steps: the deprecated name of ``max_episode_steps`` (a DeprecationWarning).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        action_mode: str = "circuit",
        condition: str | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        scenario: Scenario | None = None,
        *,
        max_steps: int | None = None,
    ):
        self.condition = _check_options(action_mode, condition, render_mode)
        self.max_episode_steps = _max_episode_steps(max_episode_steps, max_steps, None)
        self.action_mode = action_mode
        self.render_mode = render_mode
        limit = _NO_LIMIT if self.max_episode_steps is None else self.max_episode_steps
        self._native_args = (1, action_mode, self.condition, limit, 0, "native",
                             _scenario_toml(scenario))
        self._envs = _native_envs(self._native_args, render_mode == "rgb_array")
        self._out = self._envs.outputs()
        self.observation_space, self.action_space = _spaces(self._envs, action_mode)
        self._started = False
        self._seeded = False

    @property
    def max_steps(self) -> int | None:
        """The deprecated name of ``max_episode_steps``."""
        return self.max_episode_steps

    def _info(self) -> dict[str, Any]:
        o = self._out
        return {
            "pose": o["pose"][0].copy(),
            "patches_left": int(o["patches_left"][0]),
            "steps": int(o["steps"][0]),
            "stasis": float(o["stasis"][0]),
            "cyclic": float(o["cyclic"][0]),
            "gate": float(o["gate"][0]),
            "fault_step": int(o["fault_step"][0]),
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

    def __getstate__(self) -> dict[str, Any]:
        return _envs_getstate(self)

    def __setstate__(self, state: dict[str, Any]) -> None:
        _envs_setstate(self, state, state.get("render_mode") == "rgb_array")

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
        action_mode, condition: as for `ForagerEnv`.
        max_episode_steps: the step limit that truncates each copy's episode, then autoreset
            (default ``MAX_EPISODE_STEPS``, 10,000; ``gymnasium.make_vec`` passes the spec's,
            as for Gymnasium's own vector envs).
        copy: True (default, as Gymnasium's vector envs): return copies of the observations
            and the other arrays. False: return views of the arrays the next step overwrites
            (no copy at all).
        lanes: 0 (default: 8 with AVX-512, else 4 with AVX2, else the portable 8), 4 or 8.
        code: ``"native"`` (default) or ``"portable"`` (the lane code compiled for no
            particular instruction set; same bits).
        scenario, max_steps: as for `ForagerEnv`.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        action_mode: str = "circuit",
        condition: str | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        copy: bool = True,
        lanes: int = 0,
        code: str = "native",
        scenario: Scenario | None = None,
        *,
        max_steps: int | None = None,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs: expected an int, got {type(num_envs).__name__}")
        if num_envs < 1 or num_envs > _limits["lanes"]:
            raise ValueError(
                f"num_envs: expected a value in [1, {_limits['lanes']}], got {num_envs}")
        if render_mode is not None:
            raise ValueError(f"render_mode: the vector env does not render, got {render_mode!r}")
        self.condition = _check_options(action_mode, condition, None)
        self.max_episode_steps = _max_episode_steps(
            max_episode_steps, max_steps, MAX_EPISODE_STEPS
        )
        if not isinstance(copy, bool):
            raise TypeError(f"copy: expected a bool, got {type(copy).__name__}")
        if isinstance(lanes, bool) or not isinstance(lanes, (int, np.integer)):
            raise TypeError(f"lanes: expected an int, got {type(lanes).__name__}")
        if not isinstance(code, str):
            raise TypeError(f"code: expected a str, got {type(code).__name__}")
        self.num_envs = int(num_envs)
        self.action_mode = action_mode
        self.render_mode = None
        self.copy = copy
        self._native_args = (self.num_envs, action_mode, self.condition,
                             self.max_episode_steps, int(lanes), code, _scenario_toml(scenario))
        self._envs = _native_envs(self._native_args, False)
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

    @property
    def max_steps(self) -> int:
        """The deprecated name of ``max_episode_steps``."""
        return self.max_episode_steps

    def _get(self, name: str) -> np.ndarray:
        a = self._out[name]
        return a.copy() if self.copy else a

    def _info(self) -> dict[str, Any]:
        info: dict[str, Any] = {}
        for name in ("pose", "patches_left", "steps", "stasis", "cyclic", "gate", "fault_step"):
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

    def __getstate__(self) -> dict[str, Any]:
        return _envs_getstate(self)

    def __setstate__(self, state: dict[str, Any]) -> None:
        _envs_setstate(self, state, False)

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


def register_envs() -> None:
    """Registers ``unstuck/Forager-v0`` with Gymnasium (once; the package's ``gymnasium.envs``
    entry point calls it when Gymnasium loads its plugins, ``import unstuck.envs`` too)."""
    if "unstuck/Forager-v0" in gymnasium.registry:
        return
    gymnasium.register(
        id="unstuck/Forager-v0",
        entry_point="unstuck.envs:ForagerEnv",
        vector_entry_point="unstuck.envs:ForagerVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )


register_envs()
