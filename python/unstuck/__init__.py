"""unstuck: detect and escape static and cyclic behaviour in autonomous agents.

The stasis detector, the cycle detector and the gate of the C++ library, on numpy arrays:

>>> import numpy as np, unstuck
>>> bank = unstuck.DetectorBank(4, 2, unstuck.DetectorParams(dt=1.0))
>>> stasis, cyclic, gate = bank.observe(np.zeros((4, 2)), np.zeros(4))

``unstuck.gym`` (with the ``gym`` extra) wraps any Gymnasium environment with them.
``unstuck.Scenario``, ``unstuck.run`` and ``unstuck.reproduce`` run the paper's forager (a trial
with its trace; the experiment as results.json holds it); ``unstuck.benchmark`` and
``unstuck.evaluate`` give what benchmark.json and detectors.json hold. ``python -m unstuck.sweep`` runs sweeps
of scenario settings (with the ``sweep`` extra). See docs/python.md and docs/sweeps.md.
"""

from ._unstuck import (
    CycleDetector,
    DetectorBank,
    DetectorParams,
    StasisDetector,
    Scenario,
    gate_weight,
    run,
)
from .simulation import Results, benchmark, conditions, evaluate, reproduce

__all__ = [
    "CycleDetector",
    "DetectorBank",
    "DetectorParams",
    "StasisDetector",
    "Results",
    "Scenario",
    "benchmark",
    "conditions",
    "evaluate",
    "gate_weight",
    "reproduce",
    "run",
]
__version__ = "0.1.0"
