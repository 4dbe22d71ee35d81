"""unstuck: detect and escape static and cyclic behaviour in autonomous agents.

The stasis detector, the cycle detector and the gate of the C++ library, on numpy arrays:

>>> import numpy as np, unstuck
>>> bank = unstuck.DetectorBank(4, 2, unstuck.DetectorParams(dt=1.0))
>>> stasis, cyclic, gate = bank.observe(np.zeros((4, 2)), np.zeros(4))

``unstuck.gym`` (with the ``gym`` extra) wraps any Gymnasium environment with them.
``unstuck.Scenario``, ``unstuck.run`` and ``unstuck.reproduce`` run the paper's forager (a trial
with its trace; the experiment as results.json holds it). ``python -m unstuck.sweep`` runs sweeps
of scenario settings (with the ``sweep`` extra). See docs/python.md and docs/sweeps.md.
"""

from ._unstuck import (
    CycleDetector,
    DetectorBank,
    DetectorParams,
    FitReport,
    FitWarning,
    StasisDetector,
    Scenario,
    detector_levels,
    fit_detectors,
    gate_weight,
    run,
)
from .simulation import Results, conditions, reproduce

__all__ = [
    "CycleDetector",
    "DetectorBank",
    "DetectorParams",
    "FitReport",
    "FitWarning",
    "StasisDetector",
    "Results",
    "Scenario",
    "conditions",
    "detector_levels",
    "fit_detectors",
    "gate_weight",
    "reproduce",
    "run",
]
__version__ = "0.1.0"
