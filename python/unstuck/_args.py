"""Checks of the public functions' arguments: a TypeError or ValueError that names the argument
and says what was expected, before anything reaches the compiled module (whose own message for a
wrong type would name neither)."""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence

import numpy as np

UINT64_END = 2**64


def type_name(value: Any) -> str:
    return type(value).__name__


INT = (-(2**31), 2**31 - 1)  # the compiled functions' int arguments (trials, trial, ...)
LLONG = (-(2**63), 2**63 - 1)  # and their long long ones (max_steps)


def integer(value: Any, name: str, c_range: tuple, expected: str) -> int:
    """An int (or numpy integer; not a bool) that fits the compiled argument's C type
    (`c_range`); the compiled function checks its range and says what it expects, as
    `expected` says here for a value too large (or small) for the C type."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an int, got {type_name(value)}")
    if not c_range[0] <= value <= c_range[1]:
        raise ValueError(f"{name}: expected {expected}, got {int(value)}")
    return int(value)


def seed(value: Any, name: str = "seed") -> int:
    """A seed: an int in [0, 2**64), the range of every seed of the command line."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an int in [0, 2**64), got {type_name(value)}")
    if not 0 <= value < UINT64_END:
        raise ValueError(f"{name}: expected an int in [0, 2**64) (an unsigned 64-bit seed), "
                         f"got {int(value)}")
    return int(value)


def string(value: Any, name: str) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a str, got {type_name(value)}")
    return value


def boolean(value: Any, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}: expected a bool, got {type_name(value)}")
    return bool(value)


def names(value: Any, name: str) -> Optional[list]:
    """None, or a list of names (a list or tuple of str; a bare str is refused: it is one name
    spelled out, not a list of them)."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name}: expected a list of names, got a {type_name(value)} "
                        f"(write [{value!r}] for one)")
    if not isinstance(value, Sequence):
        try:
            value = list(value)
        except TypeError:
            raise TypeError(f"{name}: expected a list of names, got {type_name(value)}") from None
    out = list(value)
    for i, item in enumerate(out):
        if not isinstance(item, str):
            raise TypeError(f"{name}[{i}]: expected a str, got {type_name(item)}")
    return out


def scenario(value: Any, name: str = "scenario"):
    """None (the built-in scenario) or an unstuck.Scenario."""
    from ._unstuck import Scenario
    if value is None or isinstance(value, Scenario):
        return value
    hint = ""
    if isinstance(value, (str, os.PathLike)):
        hint = (" (unstuck.Scenario.paper(), unstuck.Scenario.arena(family, seed=...) or "
                f"unstuck.Scenario.load({os.fspath(value)!r}))")
    raise TypeError(f"{name}: expected an unstuck.Scenario or None, got {type_name(value)}{hint}")
