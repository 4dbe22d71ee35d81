#!/usr/bin/env python3
"""The cross-checks docs/sensitivity.md shows beside a Sobol' sweep's own sensitivity.json:

    python examples/sweeps/analyse_sensitivity.py DIR [--condition stasis+cyclic]

DIR is the output directory of `python -m unstuck.sweep` run on a sobol spec (its spec.toml and
results.parquet are read). Printed, for one condition, from every variant's outcomes pooled over
its seeds (and a family's arenas), as the sweep pools them:
  - the trials and found-all counts, the lowest variant's, and the spread of the mean steps;
  - the Sobol' indices of the logarithm of the mean steps (SALib, the sweep's settings);
  - per parameter: the standardised regression coefficient of the mean steps (least squares on
    the standardised parameters, with its 95 % interval), the mean steps of the variants in the
    parameter's lowest and highest quartile, and the failed trials per quartile with a
    chi-squared test of their being equal;
  - for a family: found-all counts and mean steps per arena.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np
import pandas as pd
from SALib.analyze import sobol
from scipy import stats

from unstuck.sweep import analysis
from unstuck.sweep.spec import load_spec


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", metavar="DIR")
    ap.add_argument("--condition", default="stasis+cyclic")
    args = ap.parse_args()
    spec = load_spec(os.path.join(args.dir, "spec.toml"))
    if spec.design != "sobol":
        ap.error(f"DIR: {args.dir} holds a {spec.design} sweep, not a sobol one")
    if args.condition not in spec.conditions:
        ap.error(f"--condition: {args.condition!r} is not in the sweep ({spec.conditions})")
    frame = pd.read_parquet(os.path.join(args.dir, "results.parquet"))
    rows = frame[frame["condition"] == args.condition]
    keys = [p.key for p in spec.parameters]

    by = rows.groupby("variant")
    v = by[keys].first()
    v["found"] = by["found_all"].sum()
    v["trials"] = by["trials"].sum()
    y = analysis.outcomes(spec, frame)[args.condition]["mean_steps"]
    v["steps"] = y
    print(f"{len(v)} variants, {int(v.trials.sum()):,} trials, {int(v.found.sum()):,} found all; "
          f"lowest variant {int(v.found.min())} of {int(v.trials.iloc[0])}")
    print(f"mean steps over the variants: mean {v.steps.mean():,.0f}, sd {v.steps.std():,.0f}, "
          f"median {v.steps.median():,.0f}, min {v.steps.min():,.0f}, max {v.steps.max():,.0f}")

    if np.isnan(y).any():
        print("log mean steps: some variant found all in no trial; skipped")
    else:
        res = sobol.analyze(spec.problem(), np.log(y), calc_second_order=False,
                            conf_level=analysis.CONF_LEVEL, num_resamples=analysis.RESAMPLES,
                            seed=np.random.default_rng(spec.sample_seed))  # as the sweep
        print("Sobol' indices of log mean steps:")
        for i, k in enumerate(keys):
            print(f"  {k:28s} S1 {res['S1'][i]:+.2f} ± {res['S1_conf'][i]:.2f}   "
                  f"ST {res['ST'][i]:.2f} ± {res['ST_conf'][i]:.2f}")

    ok = v.dropna(subset=["steps"])
    x = ((ok[keys] - ok[keys].mean()) / ok[keys].std()).to_numpy()
    z = ((ok.steps - ok.steps.mean()) / ok.steps.std()).to_numpy()
    a = np.column_stack([x, np.ones(len(x))])
    coef, *_ = np.linalg.lstsq(a, z, rcond=None)
    resid = z - a @ coef
    se = np.sqrt(np.diag(resid @ resid / (len(z) - a.shape[1]) * np.linalg.inv(a.T @ a)))
    print(f"standardised regression of mean steps: R^2 {1 - resid @ resid / (z @ z):.2f}")
    for i, k in enumerate(keys):
        q = pd.qcut(v[k], 4, labels=False)
        means = v.groupby(q)["steps"].mean()
        fails = (v.trials - v.found).groupby(q).sum().to_numpy()
        test = (f"chi2 {stats.chisquare(fails).statistic:.1f}, "
                f"p {stats.chisquare(fails).pvalue:.2g}") if fails.sum() else "no failures"
        print(f"  {k:28s} SRC {coef[i]:+.2f} ± {1.96 * se[i]:.2f}; quartile means "
              f"{means.iloc[0]:,.0f} -> {means.iloc[-1]:,.0f}; failures by quartile "
              f"{', '.join(str(int(f)) for f in fails)} ({test})")

    if spec.arenas:
        per = rows.groupby("arena").agg(found=("found_all", "sum"), trials=("trials", "sum"))
        steps = (rows.found_all * rows.mean_steps.fillna(0)).groupby(rows.arena).sum()
        per["mean_steps"] = (steps / per.found).round(0)
        print("per arena:")
        print(per.to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
