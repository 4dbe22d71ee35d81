"""Helpers of the Python tests: streams that reach every case of the detectors, bits, and the
sweeps' grid and command."""

from __future__ import annotations

import contextlib
import pathlib
import shutil
import sys

import numpy as np


def streams(n_agents: int, n_sensors: int, steps: int, seed: int, tau_s: float = 0.003,
            dt: float = 0.1):
    """Samples and rewards that pass through every case of the detectors, per agent in turn:
    held still (stasis grows), periodic (events at equal intervals: cyclic hits), a drift near
    the change threshold, noise; now and then a reward, positive or negative."""
    rng = np.random.default_rng(seed)
    value = rng.uniform(-1, 1, (n_agents, n_sensors))
    period = 12.0 + (np.arange(n_agents) % 5)
    out = []
    for k in range(steps):
        regime = (k // 60 + np.arange(n_agents)) % 4
        wave = np.sin(2 * np.pi * k / period[:, None] + np.arange(n_sensors)[None, :])
        value = np.where((regime == 1)[:, None], wave, value)
        drift = value + rng.uniform(0, 2, (n_agents, n_sensors)) * tau_s * dt
        value = np.where((regime == 2)[:, None], drift, value)
        value = np.where((regime == 3)[:, None], rng.uniform(-1, 1, (n_agents, n_sensors)), value)
        u = rng.random(n_agents)
        reward = np.where(u < 0.01, 1.0, np.where(u < 0.015, -0.5, 0.0))
        out.append((np.ascontiguousarray(value), reward))
    return out


def bits(x) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(x, dtype=np.float64)).view(np.uint64)


def grid_spec_text(trials: int, max_steps: int = 300000) -> str:
    """The sweep tests' 2x2 grid of two seeds and two conditions: 8 jobs of `trials` trials."""
    return f"""\
design = "grid"
seeds = [3, 4]
trials = {trials}
max_steps = {max_steps}
conditions = ["stasis", "stasis+cyclic"]
[parameters]
"detectors.gate.tau_sigma" = [0.3, 0.5]
"detectors.stasis.k1" = [0.06, 0.1]
"""


def sweep_cmd(spec, out, *args) -> list:
    return [sys.executable, "-m", "unstuck.sweep", str(spec), "--out", str(out), *args]


def shards(out) -> list:
    """The names of the shards a sweep has written in `out`."""
    d = pathlib.Path(out) / "shards"
    return sorted(p.name for p in d.glob("*.parquet")) if d.is_dir() else []


@contextlib.contextmanager
def chromium_browser(missing):
    """Headless Chromium (Debian's, driven by Playwright over the DevTools protocol) for the
    browser tests; `missing(why)` skips or fails the test where it cannot start."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("Playwright for Python is not installed (the package's test extra)")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        missing("no Chromium on PATH")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        try:
            yield browser
        finally:
            browser.close()


def artifacts_dir(unstuck_bin, name: str) -> pathlib.Path:
    """BUILD/test-artifacts/NAME, where the browser tests keep their screenshots."""
    d = pathlib.Path(unstuck_bin).parent / "test-artifacts" / name
    d.mkdir(parents=True, exist_ok=True)
    return d


def open_offline_page(chromium, path, width: int, ready: str, hash_: str = "",
                      timeout: int = 20000):
    """A new page on the file `path` (+ `hash_`), `width` px wide, with every request but the
    file itself refused and counted (page.requests) and the script errors kept (page.errors);
    returned once the selector `ready` appears."""
    page = chromium.new_page(viewport={"width": width, "height": 1000})
    errors, requests = [], []
    page.on("pageerror", lambda e: errors.append(str(e)))
    url = pathlib.Path(path).as_uri()

    def route(r):
        if r.request.url.split("#")[0] == url:
            r.continue_()
        else:
            requests.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.goto(url + hash_)
    page.wait_for_selector(ready, timeout=timeout)
    page.errors, page.requests = errors, requests
    return page
