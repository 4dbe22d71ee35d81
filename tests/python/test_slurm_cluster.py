"""examples/sweeps/slurm_cluster.py (docs/sweeps.md, "On SLURM"): a sweep on its SLURM jobs gives
the embedded cluster's rows, also when one job is cancelled mid-sweep (scancel: what SLURM does to
a pre-empted job), and the cancelled job is replaced; the workers have the sweep's Dask settings;
closing its stdin cancels the jobs.

Needs dask-jobqueue and a SLURM that runs jobs on this machine (`sbatch` on PATH); skipped
without them (CI has neither). UNSTUCK_SLURM_QUEUE names the partition (default: the site's).
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import time

import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("distributed")
pytest.importorskip("dask_jobqueue")

from helpers import grid_spec_text, shards, sweep_cmd  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples/sweeps/slurm_cluster.py"

# Jobs of one to two seconds each here (400 trials of two conditions), so that a scancel lands
# while jobs are running.
GRID = grid_spec_text(trials=400)
JOBS = 8


def slurm_jobs(name: str) -> dict:
    """{job id: state} of this test's SLURM jobs."""
    p = subprocess.run(["squeue", "-h", "-n", name, "-o", "%i %T"], capture_output=True,
                       text=True, check=True)
    return dict(line.split() for line in p.stdout.splitlines())


def wait_until(predicate, timeout: float, proc=None) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if proc is not None and proc.poll() is not None:
            return False
        time.sleep(0.2)
    return False


def test_bad_arguments_exit_2():
    for args, message in [(["--jobs", "0"], "--jobs: expected an integer >= 1"),
                          (["--cores", "4", "--processes", "3"],
                           "--processes: 3 does not divide --cores 4"),
                          (["--check-every", "-1"], "--check-every: expected seconds > 0"),
                          (["--jobs", "2", "--wait-for", "3"],
                           "--wait-for: 3 is more than the 2 workers"),
                          (["--memory", "lots"], "--memory: expected a size like 2GB")]:
        p = subprocess.run([sys.executable, str(EXAMPLE), *args], capture_output=True, text=True,
                           timeout=60)
        assert p.returncode == 2 and message in p.stderr, (args, p.stderr)


def need_slurm():
    if shutil.which("sbatch") is None or shutil.which("squeue") is None:
        pytest.skip("no SLURM here (sbatch, squeue)")


def test_a_job_script_slurm_refuses_exits_2_and_submits_nothing(tmp_path):
    need_slurm()
    name = f"unstuck-test-{os.getpid()}-refused"
    p = subprocess.run([sys.executable, str(EXAMPLE), "--queue", "no-such-partition",
                        "--job-name", name, "--address-file", str(tmp_path / "address")],
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "sbatch --test-only refuses the job script" in p.stderr
    assert "no-such-partition" in p.stderr
    assert p.stdout == "" and not (tmp_path / "address").exists()
    assert not slurm_jobs(name)


def test_a_sweep_on_slurm_jobs_survives_scancel(tmp_path):
    need_slurm()
    spec = tmp_path / "grid.toml"
    spec.write_text(GRID)
    p = subprocess.run(sweep_cmd(spec, tmp_path / "local", "--workers", "2"),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    baseline = pd.read_parquet(tmp_path / "local/results.parquet")

    name = f"unstuck-test-{os.getpid()}"
    address_file = tmp_path / "address"
    log = tmp_path / "cluster.log"
    queue = os.environ.get("UNSTUCK_SLURM_QUEUE")
    # A lost worker's job is replaced lost-worker-timeout (15 s by default) after it left: 3 s
    # here to keep the test short.
    env = dict(os.environ, DASK_DISTRIBUTED__DEPLOY__LOST_WORKER_TIMEOUT="3s")
    cluster = subprocess.Popen(
        [sys.executable, str(EXAMPLE), "--jobs", "2", "--cores", "1", "--memory", "1GB",
         "--walltime", "00:20:00", "--job-name", name, "--wait-for", "2",
         "--address-file", str(address_file), "--log-directory", str(tmp_path / "logs"),
         "--check-every", "1", *(["--queue", queue] if queue else [])],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=log.open("w"), text=True,
        cwd=tmp_path, env=env)
    try:
        assert wait_until(address_file.exists, 300, cluster), \
            f"no workers joined in 300 s (squeue: {slurm_jobs(name)}): {log.read_text()}"
        address = address_file.read_text().strip()
        assert cluster.stdout.readline().strip() == address
        assert len(slurm_jobs(name)) == 2

        # The sweep on the two SLURM jobs: the embedded cluster's rows.
        p = subprocess.run(sweep_cmd(spec, tmp_path / "slurm", "--scheduler", address),
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        assert f"cluster {address}: 2 workers" in p.stderr
        pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "slurm/results.parquet"),
                                      baseline)

        # The workers have the sweep's settings: one job at a time, no profiler.
        from distributed import Client
        with Client(address, timeout="30s") as client:
            profile = client.run(
                lambda: __import__("dask").config.get("distributed.worker.profile.enabled"))
            assert list(profile.values()) == [False, False]
            assert client.run_on_scheduler(
                lambda dask_scheduler: dask_scheduler.WORKER_SATURATION) == 1.0

        # One job cancelled mid-sweep: its running job reruns on the other worker, the rows
        # are the same, and a new SLURM job takes the cancelled one's place.
        out = tmp_path / "cancelled"
        sweep = subprocess.Popen(sweep_cmd(spec, out, "--scheduler", address),
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert wait_until(lambda: len(shards(out)) >= 1, 300, sweep), "no job finished"
            before = slurm_jobs(name)
            assert len(shards(out)) < JOBS, "the sweep finished before the scancel"
            victim = min(before, key=int)
            subprocess.run(["scancel", victim], check=True)
            _, stderr = sweep.communicate(timeout=600)
        finally:
            sweep.kill()
        assert sweep.returncode == 0, stderr
        pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), baseline)
        assert wait_until(lambda: (victim not in (jobs := slurm_jobs(name)) and
                                   list(jobs.values()) == ["RUNNING", "RUNNING"]), 120), \
            f"job {victim} not replaced: squeue {slurm_jobs(name)}; {log.read_text()}"
        assert f"jobs ended: {victim}" in log.read_text()

        # Closing stdin stops the cluster: its jobs are cancelled, the address file removed.
        cluster.stdin.close()
        assert cluster.wait(timeout=120) == 0, log.read_text()
        assert not address_file.exists()
        assert wait_until(lambda: not slurm_jobs(name), 60), slurm_jobs(name)
    finally:
        if cluster.poll() is None:
            cluster.terminate()
            try:
                cluster.wait(timeout=60)
            except subprocess.TimeoutExpired:
                cluster.kill()
        subprocess.run(["scancel", "-n", name], check=False)
