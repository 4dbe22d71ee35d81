"""unstuck: detect and escape static and cyclic behaviour in autonomous agents.

The stasis detector, the cycle detector and the gate of the C++ library, on numpy arrays:

>>> import numpy as np, unstuck
>>> bank = unstuck.DetectorBank(4, 2, unstuck.DetectorParams(dt=1.0))
>>> stasis, cyclic, gate = bank.observe(np.zeros((4, 2)), np.zeros(4))

``unstuck.wrappers`` (with the ``gym`` extra) wraps any Gymnasium environment with them;
``unstuck.envs`` is the paper's forager as the Gymnasium env ``unstuck/Forager-v0``.
``unstuck.Scenario``, ``unstuck.run`` and ``unstuck.reproduce`` run the paper's forager (a trial
with its trace; the experiment as results.json holds it). ``python -m unstuck.sweep`` runs sweeps
of scenario settings (with the ``sweep`` extra). See docs/python.md and docs/sweeps.md.
"""

from ._unstuck import (
    CycleDetector,
    DetectorBank,
    DetectorParams,
    StasisDetector,
    Scenario,
    gate_weight,
)
from . import _signatures
from .simulation import Results, RunResult, conditions, reproduce, run

# inspect.signature and help() on the compiled classes' methods and on gate_weight.
for _cls in (CycleDetector, DetectorBank, DetectorParams, StasisDetector, Scenario):
    _signatures.add_signatures(_cls)
gate_weight = _signatures.function(gate_weight)
del _cls

__all__ = [
    "CycleDetector",
    "DetectorBank",
    "DetectorParams",
    "StasisDetector",
    "Results",
    "RunResult",
    "Scenario",
    "conditions",
    "gate_weight",
    "reproduce",
    "run",
]
__version__ = "0.1.0"
