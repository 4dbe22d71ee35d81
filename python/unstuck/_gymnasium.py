"""What the Gymnasium modules need from Gymnasium across the versions the package accepts
(pyproject.toml: gymnasium >= 1.0): ``AutoresetMode`` came with 1.1; a 1.0 vector env always
autoresets at the next step and says nothing in its metadata."""

from __future__ import annotations

import enum

try:
    from gymnasium.vector import AutoresetMode
except ImportError:  # Gymnasium 1.0

    class AutoresetMode(enum.Enum):  # type: ignore[no-redef]
        """Gymnasium 1.1's enum, with its values, for Gymnasium 1.0."""

        NEXT_STEP = "NextStep"
        SAME_STEP = "SameStep"
        DISABLED = "Disabled"


def autoreset_mode(metadata: dict) -> AutoresetMode:
    """A vector env's autoreset mode: its metadata's, else Gymnasium's default (next step)."""
    mode = metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    if isinstance(mode, str):  # written as the value by some envs
        mode = AutoresetMode(mode)
    return mode


__all__ = ["AutoresetMode", "autoreset_mode"]
