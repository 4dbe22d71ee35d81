"""python -m unstuck.sweep (docs/sweeps.md): a 2x2 grid gives the same rows with 1 and 2 workers,
with a worker process killed in the middle and after SIGINT plus --resume; a row is `unstuck
reproduce --set`'s; bad specs exit 2 naming the key and write nothing; the sampled designs'
sensitivity.json and sweep.html (loaded in headless Chromium)."""

from __future__ import annotations

import json
import os
import pathlib
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import unstuck

pd = pytest.importorskip("pandas")
psutil = pytest.importorskip("psutil")
pytest.importorskip("distributed")
pytest.importorskip("SALib")

from helpers import grid_spec_text, shards, sweep_cmd  # noqa: E402

# Jobs of about half a second each here (40 trials of two conditions), so that a kill or a
# SIGINT lands while jobs are running.
GRID = grid_spec_text(trials=40)
JOBS = 8


def run_sweep(spec, out, *args, timeout=600):
    return subprocess.run(sweep_cmd(spec, out, *args), capture_output=True, text=True,
                          timeout=timeout)


def wait_for(predicate, proc, timeout=300):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


@pytest.fixture(scope="module")
def grid_spec(tmp_path_factory):
    d = tmp_path_factory.mktemp("grid")
    (d / "grid.toml").write_text(GRID)
    return d / "grid.toml"


@pytest.fixture(scope="module")
def baseline(grid_spec, tmp_path_factory):
    out = tmp_path_factory.mktemp("one") / "out"
    p = run_sweep(grid_spec, out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    return pd.read_parquet(out / "results.parquet")


def test_grid_has_every_row_and_column(baseline):
    assert list(baseline.columns) == [
        "variant", "job", "detectors.gate.tau_sigma", "detectors.stasis.k1", "seed",
        "condition", "trials", "found_all", "mean_steps", "median_steps", "sd_steps"]
    assert len(baseline) == 4 * 2 * 2
    combos = set(zip(baseline["detectors.gate.tau_sigma"], baseline["detectors.stasis.k1"],
                     baseline["seed"], baseline["condition"]))
    assert len(combos) == 16
    assert (baseline["trials"] == 40).all()
    assert baseline["job"].nunique() == JOBS
    # The settings matter: the variants' outcomes are not all alike.
    assert baseline.groupby("variant")["mean_steps"].sum().nunique() == 4


def test_two_workers_give_the_same_rows(grid_spec, baseline, tmp_path):
    p = run_sweep(grid_spec, tmp_path / "out", "--workers", "2")
    assert p.returncode == 0, p.stderr
    assert "2 workers" in p.stderr
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "out/results.parquet"), baseline)


def test_a_row_is_unstuck_reproduce_set(unstuck_bin, baseline, tmp_path):
    row = baseline[(baseline["variant"] == 2) & (baseline["seed"] == 4)]
    tau = float(row["detectors.gate.tau_sigma"].iloc[0])
    k1 = float(row["detectors.stasis.k1"].iloc[0])
    subprocess.run([str(unstuck_bin), "reproduce", "--seed", "4", "--trials", "40",
                    "--max-steps", "300000", "--conditions", "stasis,stasis+cyclic",
                    "--set", f"detectors.gate.tau_sigma={tau!r}",
                    "--set", f"detectors.stasis.k1={k1!r}", "--out", str(tmp_path / "r")],
                   check=True, capture_output=True, timeout=600)
    doc = json.loads((tmp_path / "r/results.json").read_text())
    for c in doc["conditions"]:
        mine = row[row["condition"] == c["name"]].iloc[0]
        assert mine["found_all"] == c["found_all"] and mine["trials"] == c["trials"]
        assert mine["mean_steps"] == c["mean_steps"] and mine["sd_steps"] == c["sd_steps"]
        steps = sorted(r["steps"] for r in c["runs"] if r["found_all"])
        n = len(steps)
        median = steps[n // 2] if n % 2 else (steps[n // 2 - 1] + steps[n // 2]) / 2
        assert mine["median_steps"] == median


FAMILY = """\
design = "grid"
seeds = [3]
trials = 12
max_steps = 200000
conditions = ["stasis+cyclic"]
scenario = { family = "box-canyon", seeds = [5, 8] }
[parameters]
"detectors.gate.tau_sigma" = [0.3, 0.5]
"""


def test_a_family_sweep_runs_each_variant_on_each_arena(unstuck_bin, tmp_path):
    (tmp_path / "family.toml").write_text(FAMILY)
    p = run_sweep(tmp_path / "family.toml", tmp_path / "out", "--workers", "2")
    assert p.returncode == 0, p.stderr
    assert "2 variants x 2 box-canyon arenas x 1 seeds = 4 jobs" in p.stderr
    frame = pd.read_parquet(tmp_path / "out/results.parquet")
    assert list(frame.columns) == [
        "variant", "job", "detectors.gate.tau_sigma", "arena", "seed", "condition", "trials",
        "found_all", "mean_steps", "median_steps", "sd_steps"]
    assert frame["arena"].tolist() == [5, 8, 5, 8] and frame["variant"].tolist() == [0, 0, 1, 1]
    assert frame["arena"].dtype == "uint64"
    # The arenas differ, and so do their outcomes.
    assert frame.groupby("arena")["mean_steps"].sum().nunique() == 2
    # A row: the arena `unstuck arena` writes, then `unstuck reproduce` in it.
    row = frame.iloc[3]
    tau = float(row["detectors.gate.tau_sigma"])
    arena = tmp_path / "arena.toml"
    subprocess.run([str(unstuck_bin), "arena", "--family", "box-canyon", "--seed", "8",
                    "--write", str(arena)], check=True, capture_output=True)
    subprocess.run([str(unstuck_bin), "reproduce", "--scenario", str(arena), "--seed", "3",
                    "--trials", "12", "--max-steps", "200000", "--conditions", "stasis+cyclic",
                    "--set", f"detectors.gate.tau_sigma={tau!r}",
                    "--out", str(tmp_path / "r")], check=True, capture_output=True, timeout=600)
    c = json.loads((tmp_path / "r/results.json").read_text())["conditions"][0]
    assert (row["found_all"], row["trials"]) == (c["found_all"], c["trials"])
    assert (row["mean_steps"], row["sd_steps"]) == (c["mean_steps"], c["sd_steps"])
    page = (tmp_path / "out/sweep.html").read_text()
    assert "box-canyon arenas 5, 8" in page and "unstuck arena --family" in page


def test_a_grid_of_ints_and_floats_has_one_column_type(tmp_path):
    # Each shard holds one value; the column's type is the grid's, not the value's.
    (tmp_path / "mixed.toml").write_text(
        'design = "grid"\ntrials = 2\nmax_steps = 2000\n[parameters]\n'
        '"body.k_v" = [1, 1.5]\n"arena.patches[0].size" = [2, 3]\n')
    p = run_sweep(tmp_path / "mixed.toml", tmp_path / "out", "--workers", "1")
    assert p.returncode == 0, p.stderr
    frame = pd.read_parquet(tmp_path / "out/results.parquet")
    assert frame["body.k_v"].dtype == "float64" and frame["body.k_v"].tolist() == [1, 1, 1.5, 1.5]
    assert frame["arena.patches[0].size"].dtype == "int64"
    assert frame["arena.patches[0].size"].tolist() == [2, 3, 2, 3]


def worker_processes(pid):
    return [c for c in psutil.Process(pid).children(recursive=True)
            if "spawn_main" in " ".join(c.cmdline())]


def test_a_worker_killed_mid_run_loses_nothing(grid_spec, baseline, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.Popen(sweep_cmd(grid_spec, out, "--workers", "2"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for(lambda: len(shards(out)) >= 1, proc), "no job finished"
        workers = worker_processes(proc.pid)
        assert len(workers) == 2
        assert len(shards(out)) < JOBS, "the sweep finished before the kill"
        workers[0].kill()
        _, stderr = proc.communicate(timeout=600)
    finally:
        proc.kill()
    assert proc.returncode == 0, stderr
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), baseline)


def test_sigint_keeps_finished_shards_and_resume_completes(grid_spec, baseline, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.Popen(sweep_cmd(grid_spec, out, "--workers", "2"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for(lambda: len(shards(out)) >= 1, proc), "no job finished"
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    kept = shards(out)
    assert 1 <= len(kept) < JOBS, kept
    assert not (out / "results.parquet").exists()
    assert "--resume" in stderr
    # Nothing but whole shards: each reads back with its job's rows.
    for name in kept:
        part = pd.read_parquet(out / "shards" / name)
        assert len(part) == 2 and (part["job"] + ".parquet" == name).all()
    # Without --resume the directory is refused; with it the sweep completes.
    p = run_sweep(grid_spec, out, "--workers", "2")
    assert p.returncode == 2 and "--resume" in p.stderr
    p = run_sweep(grid_spec, out, "--workers", "2", "--resume")
    assert p.returncode == 0, p.stderr
    assert f"{len(kept)} finished before" in p.stderr
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), baseline)


def dask_env() -> dict:
    """The environment of a Dask process started by hand with `--dask-env`'s settings."""
    out = subprocess.run([sys.executable, "-m", "unstuck.sweep", "--dask-env"], check=True,
                         capture_output=True, text=True, timeout=120).stdout
    env = dict(os.environ)
    for line in out.splitlines():
        name, value = line.removeprefix("export ").split("=", 1)
        env[name] = shlex.split(value)[0]
    return env


class HandCluster:
    """A scheduler started by hand, as docs/sweeps.md shows, and workers added to it later; they
    share nothing with the sweep but the package."""

    def __init__(self, tmp_path, env):
        self.tmp, self.env, self.procs = tmp_path, env, []
        file = tmp_path / "scheduler.json"
        self._start(["distributed.cli.dask_scheduler", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(file)], env)
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        self.address = json.loads(file.read_text())["address"]

    def _start(self, args, env):
        self.procs.append(subprocess.Popen([sys.executable, "-m", *args], env=env,
                                           stdout=subprocess.DEVNULL,
                                           stderr=subprocess.DEVNULL, cwd=self.tmp))

    def add_workers(self, n, env=None):
        self._start(["distributed.cli.dask_worker", self.address, "--nworkers", str(n),
                     "--nthreads", "1", "--no-dashboard"], env or self.env)

    def close(self):
        for proc in reversed(self.procs):
            proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()


def start_sweep(spec, out, log, *args):
    return subprocess.Popen(sweep_cmd(spec, out, *args), stdout=subprocess.DEVNULL,
                            stderr=open(log, "w"), text=True)


def test_an_existing_cluster_gives_the_same_rows(grid_spec, baseline, tmp_path):
    # The sweep starts before any worker has joined, waits for them (saying so), then runs.
    cluster = HandCluster(tmp_path, dask_env())
    try:
        log = tmp_path / "sweep.log"
        proc = start_sweep(grid_spec, tmp_path / "out", log, "--scheduler", cluster.address)
        assert wait_for(lambda: "waiting for workers to join" in log.read_text(), proc, 120), \
            log.read_text()
        assert "no workers yet" in log.read_text()
        cluster.add_workers(2)
        assert proc.wait(timeout=600) == 0, log.read_text()
        assert f"cluster {cluster.address}: 0 workers" in log.read_text()
        pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "out/results.parquet"),
                                      baseline)
        assert json.loads((tmp_path / "out/timing.json").read_text())["workers"] == 2
        # --dask-env gave the scheduler and the workers the embedded cluster's settings.
        from distributed import Client

        import dask
        from unstuck.sweep.engine import QUIET
        get = lambda: {k: dask.config.get(k) for k in QUIET}  # noqa: E731
        with Client(cluster.address, timeout="30s") as client:
            assert client.run_on_scheduler(get) == QUIET
            assert list(client.run(get).values()) == [QUIET, QUIET]
        p = run_sweep(grid_spec, tmp_path / "other", "--scheduler", cluster.address,
                      "--workers", "2")
        assert p.returncode == 2 and "--workers" in p.stderr
    finally:
        cluster.close()


def test_a_worker_of_another_build_is_refused(grid_spec, tmp_path):
    # A worker that joins mid-sweep runs a copy of the package that says it is another version:
    # its jobs refuse to run, naming it, and the sweep fails without results.
    import unstuck
    other = tmp_path / "other"
    shutil.copytree(pathlib.Path(unstuck.__file__).parent, other / "unstuck")
    init = other / "unstuck" / "__init__.py"
    init.write_text(init.read_text().replace(f'__version__ = "{unstuck.__version__}"',
                                             '__version__ = "0.0.0+other"'))
    env = dask_env()
    cluster = HandCluster(tmp_path, env)
    try:
        log = tmp_path / "sweep.log"
        proc = start_sweep(grid_spec, tmp_path / "out", log, "--scheduler", cluster.address)
        assert wait_for(lambda: "no workers yet" in log.read_text(), proc, 120), log.read_text()
        cluster.add_workers(1, env={**env, "PYTHONPATH": str(other)})
        assert proc.wait(timeout=600) == 1, log.read_text()
        text = log.read_text()
        assert re.search(r"WorkerMismatch: the worker on \S+ \(pid \d+\) runs unstuck "
                         r"0\.0\.0\+other .*, the sweep " + re.escape(unstuck.__version__) +
                         r" .*install the same build on every worker", text), text
        assert "8 jobs failed" in text
        assert not (tmp_path / "out/results.parquet").exists() and shards(tmp_path / "out") == []
    finally:
        cluster.close()


def test_dask_env_prints_the_settings(tmp_path):
    env = dask_env()
    from unstuck.sweep.engine import QUIET
    assert len([k for k in env if k.startswith("DASK_") and k not in os.environ]) >= len(QUIET)
    assert env["DASK_DISTRIBUTED__SCHEDULER__WORK_STEALING"] == "False"
    p = run_sweep("spec.toml", tmp_path / "out", "--dask-env", timeout=120)
    assert p.returncode == 2 and "--dask-env: takes no spec" in p.stderr
    p = subprocess.run([sys.executable, "-m", "unstuck.sweep"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and "SPEC.toml" in p.stderr


BAD = [
    ('design = "grid"\nfrobnicate = 1\n[parameters]\n"dt" = [0.1]\n',
     r"frobnicate: unknown key"),
    ('design = "grid"\n[parameters]\n"detectors.gate.tau_sigma" = []\n',
     r'parameters\."detectors\.gate\.tau_sigma": empty list'),
    ('design = "sobol"\nsamples = 8\n[parameters]\n'
     '"detectors.stasis.k1" = { low = 0.2, high = 0.1 }\n',
     r'parameters\."detectors\.stasis\.k1": low > high'),
    ('design = "latin"\n[parameters]\n"dt" = [0.1]\n', r"design: unknown design 'latin'"),
    ('design = "grid"\n[parameters]\n"detectors.gate.nope" = [1]\n',
     r'parameters\."detectors\.gate\.nope": .*unknown key'),
    ('design = "grid"\n[parameters]\n"detectors.gate.tau_sigma" = [0.3, 2.0]\n',
     r'parameters\."detectors\.gate\.tau_sigma": .*expected a value in'),
    ('design = "grid"\nconditions = ["lazy"]\n[parameters]\n"dt" = [0.1]\n',
     r"conditions: unknown condition 'lazy'"),
    ('design = "random"\n[parameters]\n"dt" = { low = 0.05, high = 0.1 }\n',
     r"samples: expected an integer >= 1"),
    ('design = "grid"\nseeds = []\n[parameters]\n"dt" = [0.1]\n', r"seeds: expected a non-empty"),
    ('design = "grid"\n[parameters\n', r"TOML syntax error"),
    ('design = "grid"\nscenario = { family = "mazes", seeds = [1] }\n[parameters]\n'
     '"dt" = [0.1]\n', r"scenario\.family: unknown arena family 'mazes'"),
    ('design = "grid"\nscenario = { family = "maze", seeds = [] }\n[parameters]\n'
     '"dt" = [0.1]\n', r"scenario\.seeds: expected a non-empty list"),
    ('design = "grid"\nscenario = { family = "maze", seeds = [1, 1] }\n[parameters]\n'
     '"dt" = [0.1]\n', r"scenario\.seeds: a seed is listed twice"),
    ('design = "grid"\nscenario = { family = "maze", seed = 1 }\n[parameters]\n'
     '"dt" = [0.1]\n', r"scenario\.seed: unknown key"),
    ('design = "grid"\nscenario = { family = "paper", seeds = [1] }\n[parameters]\n'
     '"dt" = [0.1]\n', r"scenario\.family: the paper family has one arena"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_a_bad_spec_exits_2_naming_it_and_writes_nothing(tmp_path, text, message):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    p = run_sweep(spec, tmp_path / "out", timeout=120)
    assert p.returncode == 2, p.stderr
    assert re.search(r"bad\.toml: " + message, p.stderr), p.stderr
    assert not (tmp_path / "out").exists()


def test_bad_arguments_exit_2(grid_spec, tmp_path):
    p = run_sweep(grid_spec, tmp_path / "out", "--workers", "0", timeout=120)
    assert p.returncode == 2 and "--workers" in p.stderr
    p = subprocess.run([sys.executable, "-m", "unstuck.sweep", str(grid_spec)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "--out" in p.stderr
    assert not (tmp_path / "out").exists()


SOBOL = """\
design = "{design}"
seeds = [1]
trials = 3
max_steps = 20000
conditions = ["stasis+cyclic"]
samples = 4
[parameters]
"detectors.gate.tau_sigma" = {{ low = 0.2, high = 0.6 }}
"detectors.stasis.k1" = {{ low = 0.04, high = 0.16, log = true }}
"detectors.gate.w_max" = {{ low = 4.0, high = 12.0 }}
"""

CHECKER = """<script>
window.__errors = [];
window.addEventListener('error', function (e) {
  window.__errors.push(String(e.message || 'error'));
}, true);
window.addEventListener('load', function () {
  var d = document.createElement('pre');
  d.textContent = 'UNSTUCK-CHECK bars=' + document.querySelectorAll('svg rect.bar').length +
    ' drawn=' + Array.prototype.filter.call(document.querySelectorAll('svg rect.bar'),
      function (r) { return r.getBBox().width > 0; }).length +
    ' intervals=' + document.querySelectorAll('svg path.interval').length +
    ' effects=' + document.querySelectorAll('svg.effect').length +
    ' errors=' + window.__errors.length + ' END';
  document.body.appendChild(d);
});
</script>"""


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return name
    if os.environ.get("UNSTUCK_REQUIRE_CHROMIUM"):
        pytest.fail("UNSTUCK_REQUIRE_CHROMIUM is set but no chromium is installed")
    pytest.skip("chromium is not installed (scripts/test.sh installs it)")


def check_page(browser, page: pathlib.Path, profile: pathlib.Path):
    dom = subprocess.run(
        ["timeout", "60", browser, "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", "--disable-extensions", "--disable-dev-shm-usage",
         f"--user-data-dir={profile}", "--virtual-time-budget=10000", "--dump-dom",
         page.as_uri()], capture_output=True, text=True).stdout
    m = re.search(r"UNSTUCK-CHECK bars=(\d+) drawn=(\d+) intervals=(\d+) effects=(\d+) "
                  r"errors=(\d+) END", dom)
    assert m, dom[:500]
    return dict(zip(["bars", "drawn", "intervals", "effects", "errors"], map(int, m.groups())))


def test_sobol_sensitivity_and_page(tmp_path):
    spec = tmp_path / "sobol.toml"
    spec.write_text(SOBOL.format(design="sobol"))
    p = run_sweep(spec, tmp_path / "out", "--workers", "2")
    assert p.returncode == 0, p.stderr
    frame = pd.read_parquet(tmp_path / "out/results.parquet")
    assert frame["variant"].nunique() == 4 * (3 + 2)  # Saltelli: N (D + 2) without 2nd order
    lo, hi = frame["detectors.stasis.k1"].min(), frame["detectors.stasis.k1"].max()
    assert 0.04 <= lo < hi <= 0.16
    sens = json.loads((tmp_path / "out/sensitivity.json").read_text())
    assert sens["design"] == "sobol" and sens["variants"] == 20
    # The indices and their bootstrap intervals are the same every time (sample_seed 0 too).
    from unstuck.sweep import analysis
    from unstuck.sweep.spec import load_spec
    again = json.loads(json.dumps(analysis.sensitivity(load_spec(spec), frame)))
    assert again == {k: v for k, v in sens.items() if k != "command"}
    # sensitivity.md's cross-checks on the same directory.
    script = pathlib.Path(__file__).resolve().parents[2] / "examples/sweeps/analyse_sensitivity.py"
    out = subprocess.run([sys.executable, str(script), str(tmp_path / "out")], check=True,
                         capture_output=True, text=True, timeout=300).stdout
    assert out.startswith(f"20 variants, {int(frame['trials'].sum())} trials, "
                          f"{int(frame['found_all'].sum())} found all")
    for key in ("detectors.gate.tau_sigma", "detectors.stasis.k1", "detectors.gate.w_max"):
        assert re.search(re.escape(key) + r"\s+SRC [+-]\d\.\d\d ± \d\.\d\d; quartile means", out)
    for metric in ("found_all_rate", "mean_steps"):
        entry = sens["conditions"]["stasis+cyclic"][metric]
        if entry["parameters"]:
            assert set(entry["parameters"]) == {"detectors.gate.tau_sigma",
                                                "detectors.stasis.k1", "detectors.gate.w_max"}
            for v in entry["parameters"].values():
                assert set(v) == {"S1", "S1_conf", "ST", "ST_conf"}
                assert v["ST_conf"] is not None and v["ST_conf"] >= 0
    assert sens["conditions"]["stasis+cyclic"]["mean_steps"]["parameters"]

    # The bars as standalone SVG files too, one per condition and metric with indices.
    import xml.etree.ElementTree as ET
    svgs = sorted((tmp_path / "out/figures").glob("*.svg"))
    assert [p.name for p in svgs] == sorted(
        f"sensitivity-stasis+cyclic-{m}.svg" for m in ("found_all_rate", "mean_steps")
        if sens["conditions"]["stasis+cyclic"][m]["parameters"])
    for p in svgs:
        root = ET.parse(p).getroot()
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert len(root.findall(".//{http://www.w3.org/2000/svg}rect[@class='bar']")) == 6

    html = (tmp_path / "out/sweep.html").read_text()
    assert "http://" not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")
    assert "https://" not in html and "<script" not in html
    browser = chromium()
    checked = html.replace("<head>", "<head>" + CHECKER, 1)
    (tmp_path / "checked.html").write_text(checked)
    ok = check_page(browser, tmp_path / "checked.html", tmp_path / "profile1")
    bars = 2 * 3 * sum(bool(sens["conditions"]["stasis+cyclic"][m]["parameters"])
                       for m in ("found_all_rate", "mean_steps"))
    assert ok["errors"] == 0 and ok["bars"] == bars and ok["drawn"] == bars
    assert ok["intervals"] == bars
    assert ok["effects"] == 3 * 2
    # The check can fail: a script error and a page without its figures are both caught.
    bad = checked.replace("</body>", "<script>undefined_function();</script></body>")
    bad = re.sub(r'<svg class="bars".*?</svg>', "", bad, count=1, flags=re.S)
    (tmp_path / "bad.html").write_text(bad)
    b = check_page(browser, tmp_path / "bad.html", tmp_path / "profile2")
    assert b["errors"] >= 1 and b["bars"] < bars


def test_morris_sensitivity(tmp_path):
    spec = tmp_path / "morris.toml"
    spec.write_text(SOBOL.format(design="morris"))
    p = run_sweep(spec, tmp_path / "out", "--workers", "2")
    assert p.returncode == 0, p.stderr
    sens = json.loads((tmp_path / "out/sensitivity.json").read_text())
    assert sens["design"] == "morris" and sens["variants"] == 4 * (3 + 1)
    entry = sens["conditions"]["stasis+cyclic"]["mean_steps"]["parameters"]
    assert set(next(iter(entry.values()))) == {"mu_star", "mu_star_conf", "mu", "sigma"}
    assert all(v["mu_star"] >= 0 for v in entry.values())
    # Each Morris trajectory moves one parameter at a time by the same step.
    frame = pd.read_parquet(tmp_path / "out/results.parquet").drop_duplicates("variant")
    k1 = frame["detectors.stasis.k1"].to_numpy()
    assert len(set(k1.round(12))) <= 4  # four levels (in log space)


def test_sweep_results_keep_every_seed_exactly(tmp_path):
    # results.parquet and its shards hold the seed as uint64 whatever the values: the largest
    # seed survives concat and a Parquet round trip, and its row replays.
    from unstuck.sweep import engine
    from unstuck.sweep.spec import parse_spec

    spec = parse_spec({"design": "grid", "seeds": [1, 2**64 - 1], "trials": 2,
                       "max_steps": 3000, "conditions": ["stasis"],
                       "parameters": {"detectors.gate.tau_sigma": [0.4]}}, "<dict>")
    jobs = engine.jobs_of(spec)
    os.makedirs(tmp_path / "shards")
    for j in jobs:
        engine.write_shard(str(tmp_path), spec, j, engine.run_job(j)["rows"])
    small = pd.read_parquet(engine.shard_path(str(tmp_path), jobs[0]))
    assert small["seed"].dtype == "uint64" and small["seed"].tolist() == [1]
    frame = engine.assemble(str(tmp_path), spec, jobs)
    assert frame["seed"].dtype == "uint64" and frame["seed"].tolist() == [1, 2**64 - 1]
    both = pd.concat([small, pd.read_parquet(tmp_path / "results.parquet")], ignore_index=True)
    assert both["seed"].dtype == "uint64" and int(both["seed"].max()) == 2**64 - 1
    row = frame.iloc[1]
    again = unstuck.reproduce(conditions=["stasis"], seed=int(row["seed"]), trials=2,
                              max_steps=3000, scenario=unstuck.Scenario.paper().set(
                                  "detectors.gate.tau_sigma", 0.4))
    assert again["conditions"][0]["found_all"] == row["found_all"]
    assert again["seed"] == 2**64 - 1


def test_the_python_api_gives_the_commands_rows(grid_spec, baseline):
    # unstuck.sweep.run: the same rows as the command, as a DataFrame, into a temporary
    # directory when given no out.
    from unstuck import sweep
    frame = sweep.run(grid_spec, workers=2, log=lambda line: None)
    pd.testing.assert_frame_equal(frame, baseline)
    assert frame["seed"].dtype == "uint64"


def test_the_python_api_takes_a_dict_and_warns_of_wide_intervals(tmp_path):
    from unstuck import sweep
    doc = {"design": "sobol", "seeds": [1], "trials": 3, "max_steps": 20000,
           "conditions": ["stasis+cyclic"], "samples": 4,
           "parameters": {"detectors.gate.tau_sigma": {"low": 0.2, "high": 0.6},
                          "detectors.stasis.k1": {"low": 0.04, "high": 0.16, "log": True}}}
    with pytest.warns(sweep.SensitivityWarning, match=r"samples = 4, wider than ±0\.1"):
        frame = sweep.run(doc, tmp_path / "out", workers=2, log=lambda line: None)
    assert frame["variant"].nunique() == 4 * (2 + 2)
    pd.testing.assert_frame_equal(frame, pd.read_parquet(tmp_path / "out/results.parquet"))
    sens = json.loads((tmp_path / "out/sensitivity.json").read_text())
    assert sens["warnings"]
    for w in sens["warnings"]:
        assert w["widest_half_width"] > w["asked_half_width"] == 0.1
        # the half-width falls as 1/sqrt(N): the samples that would give +-0.1, a power of 2
        assert w["samples_needed"] >= 4 * (w["widest_half_width"] / 0.1) ** 2
        assert w["samples_needed"] & (w["samples_needed"] - 1) == 0
    assert "Too few samples for narrow intervals" in (tmp_path / "out/sweep.html").read_text()
    assert 'design = "sobol"' in (tmp_path / "out/spec.toml").read_text()


def test_a_wide_enough_sample_does_not_warn():
    # The check itself, on made-up intervals: narrow ones pass, one wide one warns.
    from unstuck.sweep import analysis
    from unstuck.sweep.spec import parse_spec
    spec = parse_spec({"design": "sobol", "samples": 64, "parameters": {
        "detectors.gate.tau_sigma": {"low": 0.2, "high": 0.6}}}, "<dict>")
    narrow = {"parameters": {"k": {"S1": 0.5, "S1_conf": 0.05, "ST": 0.6, "ST_conf": 0.09}}}
    assert analysis._interval_check(spec, "stasis", "mean_steps", narrow) is None
    wide = {"parameters": {"k": {"S1": 0.5, "S1_conf": 0.05, "ST": 0.6, "ST_conf": 0.4}}}
    w = analysis._interval_check(spec, "stasis", "mean_steps", wide)
    assert w["samples_needed"] == 1024  # 64 * (0.4 / 0.1)**2


@pytest.mark.parametrize(
    "call, error, match",
    [(lambda s: s.run(3), TypeError, r"^spec: expected the path"),
     (lambda s: s.run({"design": "grid"}), "SpecError", r"^<dict>: parameters"),
     (lambda s: s.run({"design": "grid", "parameters": {"x.y": [1]}}), "SpecError",
      r"^<dict>: parameters"),
     (lambda s: s.run({"design": "spiral"}), "SpecError", r"^<dict>: design"),
     (lambda s: s.run("/nonexistent/spec.toml"), "SpecError", r"/nonexistent/spec\.toml"),
     (lambda s: s.run({"design": "grid", "parameters": {"body.k_v": [1.0]}}, workers=0),
      ValueError, r"^workers: expected a number >= 1"),
     (lambda s: s.run({"design": "grid", "parameters": {"body.k_v": [1.0]}}, workers="2"),
      TypeError, r"^workers"),
     (lambda s: s.run({"design": "grid", "parameters": {"body.k_v": [1.0]}}, workers=2,
                      scheduler="tcp://x:1"), ValueError, r"^workers: not with scheduler"),
     (lambda s: s.run({"design": "grid", "parameters": {"body.k_v": [1.0]}}, out=5),
      TypeError, r"^out")])
def test_the_python_api_raises_on_bad_input(call, error, match):
    from unstuck import sweep
    if error == "SpecError":
        error = sweep.SpecError
    with pytest.raises(error, match=match):
        call(sweep)


def test_the_python_api_refuses_an_out_that_is_a_file(tmp_path):
    from unstuck import sweep
    (tmp_path / "f").write_text("")
    with pytest.raises(FileExistsError, match=r"^out: .* is not a directory"):
        sweep.run({"design": "grid", "parameters": {"body.k_v": [1.0]}}, tmp_path / "f")


@pytest.mark.parametrize("ys", [[1.0, 0.85, 0.9, 1.0], [1.0, 1.0, 1.0, 1.0]])
def test_effect_panel_dots_are_inside_the_frame(ys):
    # A grid's variants sit at the ends of its ranges: their dots must be drawn inside the
    # panel's frame (with room for their radius), not on it, and above the binned line.
    from unstuck.sweep import analysis
    svg = analysis._effect(np.array([0.3, 0.3, 0.5, 0.5]), np.array(ys), "k", "found_all_rate",
                           False)
    frame = re.search(r'<rect x="([\d.]+)" y="([\d.]+)" width="([\d.]+)" height="([\d.]+)"', svg)
    x, y, w, h = map(float, frame.groups())
    dots = re.findall(r'<circle class="variant" cx="([\d.]+)" cy="([\d.]+)" r="([\d.]+)"', svg)
    assert len(dots) == 4
    for cx, cy, r in ((float(a), float(b), float(c)) for a, b, c in dots):
        assert x + r < cx < x + w - r and y + r < cy < y + h - r, (cx, cy)
    assert svg.index('class="binned"') < svg.index('class="variant"')
