"""unstuck: detect and escape static and cyclic behaviour in autonomous agents.

The stasis detector, the cycle detector and the gate of the C++ library, on numpy arrays:

>>> import numpy as np, unstuck
>>> bank = unstuck.DetectorBank(4, 2, unstuck.DetectorParams(dt=1.0))
>>> stasis, cyclic, gate = bank.observe(np.zeros((4, 2)), np.zeros(4))

``unstuck.gym`` (with the ``gym`` extra) wraps any Gymnasium environment with them.
``unstuck.run_trial`` and ``unstuck.run_experiment`` run the paper's forager on the built-in
scenario. See docs/python.md.
"""

from ._unstuck import (
    CycleDetector,
    DetectorBank,
    DetectorParams,
    StasisDetector,
    gate_weight,
    run_experiment,
    run_trial,
)

__all__ = [
    "CycleDetector",
    "DetectorBank",
    "DetectorParams",
    "StasisDetector",
    "gate_weight",
    "run_experiment",
    "run_trial",
]
__version__ = "0.1.0"
