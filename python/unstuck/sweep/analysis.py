"""Sensitivity of the sweep's outcomes to its parameters (SALib: Sobol' indices or Morris'
elementary effects) and the sweep's page, sweep.html: the indices as bars with their confidence
intervals, and each parameter's effect on each outcome as a scatter of the variants with the
binned mean. Self-contained: inline SVG, no script, nothing fetched."""

from __future__ import annotations

import html
import math
import warnings
from typing import Any, Dict

import numpy as np

from .spec import Spec, sample_matrix

METRICS = {"found_all_rate": "found-all rate", "mean_steps": "mean steps (trials that found all)"}
CONF_LEVEL = 0.95
RESAMPLES = 1000
#: The widest interval the analysis accepts without a warning: a Sobol' index (S1, ST) known to
#: within +-0.1 (its 95 % interval's half-width), a Morris mu* to within 10 % of the largest mu*
#: of its outcome. A wider one warns with the samples that would narrow it (the half-width falls
#: as 1/sqrt(N)).
SOBOL_HALF_WIDTH = 0.1
MORRIS_RELATIVE_HALF_WIDTH = 0.1


class SensitivityWarning(UserWarning):
    """The sweep's samples are too few for intervals as narrow as the analysis asks for."""


def _interval_check(spec: Spec, cond: str, metric: str, entry: Dict[str, Any]):
    """The warning for one outcome's intervals (None if they are narrow enough): the widest
    half-width, the width asked for, and the samples N that would give it."""
    params = entry.get("parameters") or {}
    if not params:
        return None
    if spec.design == "sobol":
        widest = max(max(abs(v["S1_conf"] or 0.0), abs(v["ST_conf"] or 0.0))
                     for v in params.values())
        target = SOBOL_HALF_WIDTH
        what = "S1/ST"
    else:
        top = max(abs(v["mu_star"] or 0.0) for v in params.values())
        widest = max(abs(v["mu_star_conf"] or 0.0) for v in params.values())
        target = MORRIS_RELATIVE_HALF_WIDTH * top
        what = "mu*"
    if not target > 0 or widest <= target:
        return None
    needed = math.ceil(spec.samples * (widest / target) ** 2)
    if spec.design == "sobol":  # Sobol' samples come in powers of 2
        needed = 1 << max(0, needed - 1).bit_length()
    return {"condition": cond, "metric": metric, "index": what, "widest_half_width": widest,
            "asked_half_width": target, "samples": spec.samples, "samples_needed": needed,
            "message": f"{cond} {METRICS[metric]}: {what} intervals up to ±{widest:.3g} with "
                       f"samples = {spec.samples}, wider than ±{target:.3g}; about "
                       f"samples = {needed} would narrow them to that"}


def outcomes(spec: Spec, frame) -> Dict[str, Dict[str, np.ndarray]]:
    """Per condition and metric, one value per variant, pooled over the seeds (and a family's
    arenas): the found-all rate (trials that found all / trials) and the mean steps over the
    trials that found all (NaN where none did)."""
    out: Dict[str, Dict[str, np.ndarray]] = {}
    n = int(frame["variant"].max()) + 1
    for cond in spec.conditions:
        part = frame[frame["condition"] == cond]
        found = np.zeros(n)
        trials = np.zeros(n)
        steps = np.zeros(n)
        v = part["variant"].to_numpy()
        np.add.at(found, v, part["found_all"].to_numpy())
        np.add.at(trials, v, part["trials"].to_numpy())
        weighted = np.where(part["found_all"].to_numpy() > 0,
                            part["found_all"].to_numpy() * part["mean_steps"].to_numpy(), 0.0)
        np.add.at(steps, v, weighted)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[cond] = {"found_all_rate": found / trials,
                         "mean_steps": np.where(found > 0, steps / found, np.nan)}
    return out


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_clean(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    return x


def sensitivity(spec: Spec, frame) -> Dict[str, Any]:
    """sensitivity.json: per condition, metric and parameter, S1 and ST with their confidence
    intervals (sobol) or mu*, its interval, mu and sigma (morris). A variant where no trial found
    all food has no mean steps: for that metric those variants count as max_steps (the number
    so filled is recorded)."""
    from SALib.analyze import morris, sobol
    problem = spec.problem()
    x = sample_matrix(spec)
    result: Dict[str, Any] = {
        "design": spec.design, "samples": spec.samples, "variants": int(x.shape[0]),
        "seeds": spec.seeds, "trials": spec.trials, "max_steps": spec.max_steps,
        "scenario": spec.scenario_name,
        "conf_level": CONF_LEVEL, "resamples": RESAMPLES,
        "parameters": [{"key": p.key, "low": p.low, "high": p.high, "log": p.log}
                       for p in spec.parameters],
        "conditions": {}}
    for cond, metrics in outcomes(spec, frame).items():
        per_metric = {}
        for metric, y in metrics.items():
            filled = int(np.isnan(y).sum())
            y = np.where(np.isnan(y), float(spec.max_steps), y)
            entry: Dict[str, Any] = {"filled_with_max_steps": filled, "mean": float(y.mean()),
                                     "sd": float(y.std(ddof=1)) if len(y) > 1 else None}
            if float(np.ptp(y)) == 0.0:
                entry["note"] = "the outcome is the same in every variant: no index to compute"
                entry["parameters"] = {}
            elif spec.design == "sobol":
                with warnings.catch_warnings():
                    # SALib warns when a resample's outcomes are all alike (a found-all rate
                    # of 1 in every one, say): the intervals then say how little is known.
                    warnings.simplefilter("ignore", UserWarning)
                    # A Generator, not the int: SALib's sobol.analyze leaves its bootstrap
                    # unseeded for seed 0 (`if seed:`), the spec's default.
                    s = sobol.analyze(problem, y, calc_second_order=False, conf_level=CONF_LEVEL,
                                      num_resamples=RESAMPLES,
                                      seed=np.random.default_rng(spec.sample_seed))
                entry["parameters"] = {
                    p.key: {"S1": s["S1"][i], "S1_conf": s["S1_conf"][i], "ST": s["ST"][i],
                            "ST_conf": s["ST_conf"][i]}
                    for i, p in enumerate(spec.parameters)}
            else:
                s = morris.analyze(problem, x, y, conf_level=CONF_LEVEL, num_resamples=RESAMPLES,
                                   num_levels=spec.levels, seed=spec.sample_seed)
                entry["parameters"] = {
                    p.key: {"mu_star": s["mu_star"][i], "mu_star_conf": s["mu_star_conf"][i],
                            "mu": s["mu"][i], "sigma": s["sigma"][i]}
                    for i, p in enumerate(spec.parameters)}
            per_metric[metric] = entry
        result["conditions"][cond] = per_metric
    result = _clean(result)
    # Intervals too wide for the width asked: a warning each (Python's, and in the file).
    result["warnings"] = []
    for cond, per_metric in result["conditions"].items():
        for metric, entry in per_metric.items():
            problem = _interval_check(spec, cond, metric, entry)
            if problem is not None:
                result["warnings"].append(problem)
                warnings.warn(problem["message"], SensitivityWarning, stacklevel=2)
    return result


# --- the page -------------------------------------------------------------------------------

COLOURS = {"S1": "#1f77b4", "ST": "#d62728", "mu_star": "#1f77b4", "sigma": "#ff7f0e"}


def _esc(s) -> str:
    return html.escape(str(s), quote=True)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def _nice_step(raw: float) -> float:
    """1, 2 or 5 times a power of ten, at least `raw`: tick spacing."""
    p = 10.0 ** math.floor(math.log10(raw))
    return next(m * p for m in (1, 2, 5, 10) if m * p >= raw)


def _bars(entry: Dict[str, Any], design: str) -> str:
    """Horizontal bars per parameter: S1 and ST (or mu* and sigma), each with its interval."""
    params = entry.get("parameters") or {}
    if not params:
        return f"<p>{_esc(entry.get('note', 'no indices'))}</p>"
    series = [("S1", "S1_conf"), ("ST", "ST_conf")] if design == "sobol" else \
        [("mu_star", "mu_star_conf"), ("sigma", None)]
    names = list(params)
    values = [abs(params[n][s] or 0) + abs((params[n][c] or 0) if c else 0)
              for n in names for s, c in series]
    top = max([1e-12, *values])
    if design == "sobol":
        top = max(top, 1.0)
    label_w, plot_w, row_h, bar_h = 230, 420, 34, 12
    height = 30 + row_h * len(names) + 30
    out = [f'<svg class="bars" xmlns="http://www.w3.org/2000/svg" width="{label_w + plot_w + 90}"'
           f' height="{height}" role="img">']
    x0 = label_w
    scale = plot_w / top
    neg = min([0.0, *[(params[n][s] or 0) - ((params[n][c] or 0) if c else 0)
                      for n in names for s, c in series]])
    if neg < 0:  # Sobol' estimates below 0 (noise) are drawn from a shifted axis
        scale = plot_w / (top - neg)
        x0 = label_w - neg * scale
    step = _nice_step((top - neg) / 5)
    for k in range(int(math.floor(neg / step)), int(math.ceil(top / step)) + 1):
        v = k * step
        if v < neg - 1e-12 or v > top + 1e-12:
            continue
        x = x0 + v * scale
        out.append(f'<line x1="{x:.1f}" y1="20" x2="{x:.1f}" y2="{height - 25}" '
                   f'stroke="#ddd"/><text x="{x:.1f}" y="{height - 10}" font-size="11" '
                   f'text-anchor="middle">{v:.2g}</text>')
    for i, n in enumerate(names):
        y = 25 + i * row_h
        out.append(f'<text x="{label_w - 8}" y="{y + bar_h + 4}" font-size="12" '
                   f'text-anchor="end">{_esc(n)}</text>')
        for j, (s, c) in enumerate(series):
            v = params[n][s] or 0.0
            yy = y + j * (bar_h + 2)
            left, width = (x0 + min(0.0, v) * scale), abs(v) * scale
            out.append(f'<rect class="bar" data-key="{_esc(n)}" data-index="{s}" x="{left:.1f}" '
                       f'y="{yy}" width="{max(width, 0.5):.1f}" height="{bar_h}" '
                       f'fill="{COLOURS[s]}"><title>{_esc(n)} {s} = {_fmt(v)}'
                       f'{" ± " + _fmt(params[n][c]) if c else ""}</title></rect>')
            if c and params[n][c] is not None:
                lo, hi = x0 + (v - params[n][c]) * scale, x0 + (v + params[n][c]) * scale
                mid = yy + bar_h / 2
                out.append(f'<path class="interval" d="M{lo:.1f},{mid}H{hi:.1f}M{lo:.1f},'
                           f'{mid - 4}V{mid + 4}M{hi:.1f},{mid - 4}V{mid + 4}" stroke="#000" '
                           f'fill="none"/>')
    lx = label_w
    for j, (s, c) in enumerate(series):
        label = {"S1": "S1 (first order)", "ST": "ST (total)", "mu_star": "mu*",
                 "sigma": "sigma"}[s]
        out.append(f'<rect x="{lx + j * 260}" y="4" width="12" height="12" fill="{COLOURS[s]}"/>'
                   f'<text x="{lx + j * 260 + 16}" y="14" font-size="12">{label}'
                   f'{" with " + str(int(CONF_LEVEL * 100)) + " % interval" if c else ""}</text>')
    out.append("</svg>")
    return "".join(out)


def _effect(xs: np.ndarray, ys: np.ndarray, key: str, metric: str, log: bool) -> str:
    """One parameter's effect: every variant as a dot, and the mean in ten bins as a line."""
    w, h, m = 320, 190, 58
    ok = np.isfinite(ys)
    xs_t = np.log10(xs) if log else xs
    out = [f'<svg class="effect" xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">']
    if not ok.any():
        out.append(f'<text x="10" y="20" font-size="12">{_esc(key)}: no values</text></svg>')
        return "".join(out)
    x_lo, x_hi = x_min, x_max = float(xs_t.min()), float(xs_t.max())
    y_lo, y_hi = y_min, y_max = float(ys[ok].min()), float(ys[ok].max())
    if x_hi == x_lo:
        x_hi = x_lo + 1
    if y_hi == y_lo:  # one value: in the middle of the panel
        y_lo, y_hi = y_lo - (abs(y_lo) or 1) * 0.1, y_hi + (abs(y_hi) or 1) * 0.1
    # The axes reach 6 % past the values on every side, so that no dot sits on the panel's
    # frame (a grid's variants are all at the ends of its ranges).
    x_pad, y_pad = (x_hi - x_lo) * 0.06, (y_hi - y_lo) * 0.06
    x_lo, x_hi, y_lo, y_hi = x_lo - x_pad, x_hi + x_pad, y_lo - y_pad, y_hi + y_pad
    px = lambda v: m + (v - x_lo) / (x_hi - x_lo) * (w - m - 10)  # noqa: E731
    py = lambda v: h - 30 - (v - y_lo) / (y_hi - y_lo) * (h - 50)  # noqa: E731
    out.append(f'<rect x="{m}" y="20" width="{w - m - 10}" height="{h - 50}" fill="none" '
               f'stroke="#999"/>')
    edges = np.linspace(x_lo, x_hi, 11)
    pts = []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = ok & (xs_t >= a) & (xs_t <= b)
        if sel.any():
            pts.append(f"{px((a + b) / 2):.1f},{py(float(ys[sel].mean())):.1f}")
    if len(pts) > 1:  # under the dots, which it may pass through
        out.append(f'<polyline class="binned" points="{" ".join(pts)}" fill="none" '
                   f'stroke="#d62728" stroke-width="2"/>')
    stride = max(1, int(ok.sum()) // 2000)  # at most ~2,000 dots per panel
    # Few variants (a grid's) are drawn large and solid, many (a sampled design's) small and
    # translucent, so that both show.
    r, opacity = (3.5, 0.8) if ok.sum() <= 64 else (1.6, 0.35)
    for x, y in list(zip(xs_t[ok], ys[ok]))[::stride]:
        out.append(f'<circle class="variant" cx="{px(x):.1f}" cy="{py(y):.1f}" r="{r}" '
                   f'fill="#1f77b4" fill-opacity="{opacity}"/>')
    xl = f"log10 {key}" if log else key
    out.append(f'<text x="{m}" y="14" font-size="11">{_esc(METRICS[metric])}</text>'
               f'<text x="{w / 2:.0f}" y="{h - 6}" font-size="11" text-anchor="middle">'
               f'{_esc(xl)}: {x_min:.3g} .. {x_max:.3g}</text>'
               f'<text x="{m - 4}" y="{py(y_min) + 3:.1f}" font-size="10" text-anchor="end">'
               f'{y_min:.3g}</text><text x="{m - 4}" y="{py(y_max) + 3:.1f}" font-size="10" '
               f'text-anchor="end">{y_max:.3g}</text></svg>')
    return "".join(out)


def figures(spec: Spec, sens: Dict[str, Any]) -> Dict[str, str]:
    """The sensitivity bars as standalone SVG files, by name:
    sensitivity-CONDITION-METRIC.svg (the same drawings as in sweep.html)."""
    out = {}
    for cond, metrics in sens["conditions"].items():
        for metric, entry in metrics.items():
            if entry.get("parameters"):
                svg = _bars(entry, spec.design)
                out[f"sensitivity-{cond}-{metric}.svg"] = \
                    '<?xml version="1.0" encoding="UTF-8"?>\n' + svg.replace(
                        'role="img">', 'role="img"><rect width="100%" height="100%" '
                        'fill="#fff"/><style>text{font-family:sans-serif}</style>', 1) + "\n"
    return out


def page(spec: Spec, frame, sens: Dict[str, Any] | None, command: str) -> str:
    """sweep.html."""
    outs = outcomes(spec, frame)
    values = frame.drop_duplicates("variant").sort_values("variant")
    parts = ["<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">",
             f"<title>Sweep: {_esc(spec.path)}</title><style>",
             "body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:"
             "collapse}td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px;text-align:"
             "right}th{background:#f4f4f4}.effects{display:flex;flex-wrap:wrap;gap:8px}"
             "code{background:#f4f4f4;padding:1px 3px}.warnings{background:#fff4e0;border:1px solid "
             "#e0a040;padding:0 1em}</style></head><body>",
             f"<h1>Sweep: {_esc(spec.path)}</h1>",
             f"<p>{_esc(spec.design)} design, {len(values)} variants x "
             + (f"{len(spec.arenas)} arenas x " if spec.arenas else "")
             + f"{len(spec.seeds)} seeds ({', '.join(map(str, spec.seeds))}) x {spec.trials} "
             f"trials, step limit {spec.max_steps:,}; scenario {_esc(spec.scenario_name)}. "
             f"Command: <code>{_esc(command)}</code>. Each row of results.parquet is "
             + ("<code>unstuck arena --family F --seed A --write a.toml</code> then "
                "<code>unstuck reproduce --scenario a.toml --seed S --set KEY=VALUE ...</code>"
                " for its arena and variant" if spec.arenas else
                "<code>unstuck reproduce --seed S --set KEY=VALUE ...</code> for its variant")
             + ".</p>"]
    if sens is not None and sens.get("warnings"):
        parts.append('<div class="warnings"><p><strong>Too few samples for narrow intervals'
                     '</strong> (asked: Sobol\' indices within &plusmn;'
                     f'{SOBOL_HALF_WIDTH:g}, Morris mu* within '
                     f'{MORRIS_RELATIVE_HALF_WIDTH:.0%} of the largest):</p><ul>')
        for w in sens["warnings"]:
            parts.append(f"<li>{_esc(w['message'])}</li>")
        parts.append("</ul></div>")
    for cond in spec.conditions:
        parts.append(f"<h2>{_esc(cond)}</h2>")
        for metric, label in METRICS.items():
            parts.append(f"<h3>{_esc(label)}</h3>")
            y = outs[cond][metric]
            fin = y[np.isfinite(y)]
            parts.append(f"<p>over the variants: mean {_fmt(float(fin.mean()) if len(fin) else None)}"
                         f", range {_fmt(float(fin.min()) if len(fin) else None)} .. "
                         f"{_fmt(float(fin.max()) if len(fin) else None)}"
                         f"{'; ' + str(int((~np.isfinite(y)).sum())) + ' variants found no food' if (~np.isfinite(y)).any() else ''}"
                         f"</p>")
            if sens is not None:
                entry = sens["conditions"][cond][metric]
                parts.append(_bars(entry, spec.design))
                if entry.get("parameters"):
                    cols = ["S1", "S1_conf", "ST", "ST_conf"] if spec.design == "sobol" else \
                        ["mu_star", "mu_star_conf", "mu", "sigma"]
                    parts.append("<table><tr><th>parameter</th>" +
                                 "".join(f"<th>{c}</th>" for c in cols) + "</tr>")
                    for k, row in entry["parameters"].items():
                        parts.append(f"<tr><td style=\"text-align:left\">{_esc(k)}</td>" +
                                     "".join(f"<td>{_fmt(row[c])}</td>" for c in cols) + "</tr>")
                    parts.append("</table>")
            parts.append('<div class="effects">')
            for p in spec.parameters:
                xs = values[p.key].to_numpy()
                if xs.dtype.kind not in "fiu":
                    continue
                parts.append(_effect(xs.astype(float), y, p.key, metric, p.log))
            parts.append("</div>")
    parts.append("</body></html>\n")
    return "".join(parts)
