"""Sweeps of scenario settings on Dask: ``python -m unstuck.sweep SPEC.toml --out DIR``.

One job per (variant, seed), whose trials are exactly those of ``unstuck reproduce --seed S --set
KEY=VALUE ...``; results in DIR/results.parquet, and for the sobol and morris designs the
sensitivity indices (SALib) in DIR/sensitivity.json and DIR/sweep.html. See docs/sweeps.md.
Needs the ``sweep`` extra (Dask distributed, pyarrow, SALib, pandas).
"""

from .main import main, sweep
from .spec import Spec, SpecError, load_spec, variants

__all__ = ["Spec", "SpecError", "load_spec", "main", "sweep", "variants"]
