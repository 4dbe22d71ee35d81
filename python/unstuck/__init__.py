"""unstuck: detect and escape static and cyclic behaviour in autonomous agents.

The stasis detector, the cycle detector and the gate of the C++ library, on numpy arrays:

>>> import numpy as np, unstuck
>>> bank = unstuck.DetectorBank(4, 2, unstuck.DetectorParams(dt=1.0))
>>> stasis, cyclic, gate = bank.observe(np.zeros((4, 2)), np.zeros(4))

``unstuck.wrappers`` (with the ``gym`` extra) wraps any Gymnasium environment with them;
``unstuck.envs`` is the paper's forager as the Gymnasium env ``unstuck/Forager-v0``.
``unstuck.Scenario``, ``unstuck.run`` and ``unstuck.reproduce`` run the paper's forager (a trial
with its trace; the experiment as results.json holds it); ``unstuck.benchmark`` and
``unstuck.evaluate`` give what benchmark.json and detectors.json hold. ``python -m unstuck.sweep``
runs sweeps of scenario settings (with the ``sweep`` extra); ``python -m unstuck.tune`` tunes every
benchmark condition on the same budget (docs/tuning.md). See docs/python.md and docs/sweeps.md.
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
)
from . import _signatures
from .simulation import Results, RunResult, benchmark, conditions, evaluate, reproduce, run

# inspect.signature and help() on the compiled classes' methods and on the compiled functions.
for _cls in (CycleDetector, DetectorBank, DetectorParams, FitReport, StasisDetector, Scenario):
    _signatures.add_signatures(_cls)
gate_weight = _signatures.function(gate_weight)
fit_detectors = _signatures.function(fit_detectors)
detector_levels = _signatures.function(detector_levels)
# Made by fit_detectors, never by the user: a report takes no arguments, and the warning those
# of any Warning (its message).
_signatures.no_constructor(FitReport)
_signatures.warning_signature(FitWarning)
del _cls

__all__ = [
    "CycleDetector",
    "DetectorBank",
    "DetectorParams",
    "FitReport",
    "FitWarning",
    "StasisDetector",
    "Results",
    "RunResult",
    "Scenario",
    "benchmark",
    "conditions",
    "detector_levels",
    "evaluate",
    "fit_detectors",
    "gate_weight",
    "reproduce",
    "run",
]
__version__ = "0.1.0"
