"""Sweeps of scenario settings on Dask: ``unstuck.sweep.run(spec, out)`` from Python (results as
a DataFrame), ``python -m unstuck.sweep SPEC.toml --out DIR`` from a shell.

One job per (variant, seed), whose trials are exactly those of ``unstuck reproduce --seed S --set
KEY=VALUE ...``; results in DIR/results.parquet, and for the sobol and morris designs the
sensitivity indices (SALib) in DIR/sensitivity.json, DIR/sweep.html and DIR/figures/. See
docs/sweeps.md. Needs the ``sweep`` extra (Dask distributed, pyarrow, SALib, pandas).
"""

from .analysis import SensitivityWarning
from .main import SweepError, main, run, sweep
from .spec import Spec, SpecError, load_spec, variants

__all__ = ["SensitivityWarning", "Spec", "SpecError", "SweepError", "load_spec", "main", "run",
           "sweep", "variants"]
