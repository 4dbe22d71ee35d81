"""Hostile input through the Python package: what crashed the interpreter, ate the machine's
memory or went through in silence is refused with the exception that names the argument, under
the limits the CLI applies too (unstuck/limits.hpp, exposed as unstuck._unstuck._limits)."""

from __future__ import annotations

import importlib
import pathlib
import subprocess
import time

import pytest

import unstuck
from unstuck._unstuck import _limits


def test_limits_are_the_shared_ones():
    assert _limits["threads"] == 1024
    assert _limits["max_steps"] == 10**12
    assert _limits["toml_nesting"] == 64


def test_deep_nesting_is_refused_by_load_and_set(tmp_path):
    # toml++ recursed once per level and overflowed the stack (a segfault of the interpreter).
    deep = tmp_path / "d.toml"
    deep.write_text(".".join(["a"] * 50000) + " = 1\n")
    with pytest.raises(ValueError, match=r"d.toml:1:.*nested deeper than 64 levels"):
        unstuck.Scenario.load(str(deep))
    header = tmp_path / "h.toml"
    header.write_text("[" + ".".join(["a"] * 50000) + "]\n")
    with pytest.raises(ValueError, match="nested deeper than 64 levels"):
        unstuck.Scenario.load(str(header))
    s = unstuck.Scenario.paper()
    with pytest.raises(ValueError, match="at most 64 dotted parts"):
        s.set(".".join(["a"] * 1_500_000), 1)
    assert s == unstuck.Scenario.paper()
    with pytest.raises(ValueError, match="nested deeper than 64 levels"):
        s.set("dt", "[" * 50000 + "]" * 50000)


def test_load_takes_a_path_object(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(unstuck.Scenario.paper().to_toml())
    s = unstuck.Scenario.load(pathlib.Path(path))
    assert s == unstuck.Scenario.paper()
    assert s.source == str(path)
    with pytest.raises(ValueError, match="path: expected a file name, got ''"):
        unstuck.Scenario.load("")
    with pytest.raises(TypeError):
        unstuck.Scenario.load(3)


def test_threads_beyond_the_limit_are_refused():
    # 100,000 threads aborted the interpreter ("terminate called without an active exception").
    with pytest.raises(ValueError, match="threads: expected 0 .* up to 1024, got 100000"):
        unstuck.reproduce(trials=2, max_steps=100, threads=100000)


def test_a_condition_twice_is_refused():
    with pytest.raises(ValueError,
                       match="conditions: expected each condition once, got 'stasis' twice"):
        unstuck.reproduce(conditions=["stasis", "stasis"], trials=2, max_steps=100)


def test_a_trace_that_would_not_fit_in_memory_is_refused():
    # trace=True holds a row per step: 10**12 steps grew to 24 GB before the kernel killed it.
    with pytest.raises(ValueError, match=r"max_steps: expected at most 10000000 with trace=True"):
        unstuck.run("reactive", max_steps=10**12)
    with pytest.raises(ValueError, match=r"max_steps: expected a value in \[1, 10\^12\]"):
        unstuck.run("reactive", max_steps=10**12 + 1, trace=False)
    trace, summary = unstuck.run("reactive", max_steps=50, trace=False)
    assert trace is None and summary["steps"] == 50


def test_huge_banks_and_vector_envs_are_refused_before_allocating():
    with pytest.raises(ValueError,
                       match=f"n_agents: expected at most 1048576 agents, got {10**12}"):
        unstuck.DetectorBank(10**12, 3)
    with pytest.raises(ValueError, match="n_agents \\* n_sensors: expected at most"):
        unstuck.DetectorBank(1 << 20, 1 << 20)
    gym = pytest.importorskip("gymnasium")
    importlib.import_module("unstuck.gym")  # registers unstuck/Forager-v0
    with pytest.raises(ValueError, match=r"num_envs: expected a value in \[1, 1048576\]"):
        gym.make_vec("unstuck/Forager-v0", num_envs=10**12,
                     vectorization_mode="vector_entry_point", action_mode="motors")
    with pytest.raises(ValueError, match=r"max_steps: expected a value in \[1, 10\*\*12\]"):
        gym.make("unstuck/Forager-v0", action_mode="motors", max_steps=2**70)


# ---- the sweep -----------------------------------------------------------------------------

def _sweep(spec, out, *args, timeout=300):
    from helpers import sweep_cmd
    return subprocess.run(sweep_cmd(spec, out, *args), capture_output=True, text=True,
                          timeout=timeout)


def _needs_sweep():
    pytest.importorskip("pandas")
    pytest.importorskip("distributed")
    pytest.importorskip("SALib")


def test_a_huge_design_is_refused_unless_confirmed(tmp_path):
    # 10^6 variants x 10 seeds printed nothing and held over 1 GB at 120 s.
    _needs_sweep()
    values = lambda lo, step: "[" + ", ".join(f"{lo + step * i:.4f}" for i in range(100)) + "]"
    spec = tmp_path / "huge.toml"
    spec.write_text(f"""design = "grid"
seeds = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
[parameters]
"detectors.gate.tau_sigma" = {values(0.1, 0.005)}
"detectors.stasis.k1" = {values(0.01, 0.001)}
"body.k_v" = {values(0.5, 0.01)}
""")
    start = time.monotonic()
    p = _sweep(spec, tmp_path / "out", timeout=120)
    assert p.returncode == 2, p.stderr
    assert "the grid design has 10,000,000 jobs (1,000,000 variants x 1 arenas x 10 seeds), " \
           "more than the 100,000 a sweep runs unconfirmed: pass --yes" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
    assert time.monotonic() - start < 60
    assert not (tmp_path / "out").exists()
    spec.write_text('design = "random"\nsamples = 100000000\n[parameters]\n'
                    '"dt" = { low = 0.05, high = 0.1 }\n')
    p = _sweep(spec, tmp_path / "out", timeout=120)
    assert p.returncode == 2 and "100,000,000 jobs" in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()


def test_bad_outputs_and_schedulers_exit_2_without_a_traceback(tmp_path):
    _needs_sweep()
    from helpers import grid_spec_text
    spec = tmp_path / "grid.toml"
    spec.write_text(grid_spec_text(trials=1, max_steps=100))
    # /proc takes no new directory: a stand-in for a read-only file system (root ignores modes).
    p = _sweep(spec, "/proc/unstuck-sweep-out", timeout=120)
    assert p.returncode == 2, p.stderr
    assert "--out: /proc/unstuck-sweep-out: cannot write there" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
    p = _sweep(spec, tmp_path / "out", "--scheduler", "not a url", timeout=120)
    assert p.returncode == 2, p.stderr
    assert "--scheduler: expected an address such as tcp://host:8786, got 'not a url'" \
        in p.stderr, p.stderr
    assert "Traceback" not in p.stderr


def test_resume_checks_what_the_shards_hold(tmp_path):
    # A shard copied over another's gave rows with the wrong tau_sigma; an empty or corrupt one
    # ended in a traceback.
    _needs_sweep()
    pd = pytest.importorskip("pandas")
    from helpers import grid_spec_text, shards
    spec = tmp_path / "grid.toml"
    spec.write_text(grid_spec_text(trials=2, max_steps=2000))
    out = tmp_path / "out"
    p = _sweep(spec, out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    want = pd.read_parquet(out / "results.parquet")
    names = shards(out)
    assert len(names) == 8
    d = out / "shards"
    (d / names[1]).write_bytes((d / names[0]).read_bytes())
    (d / names[2]).write_bytes(b"")
    (d / names[3]).write_bytes((d / names[3]).read_bytes()[:100])
    p = _sweep(spec, out, "--workers", "1", "--resume")
    assert p.returncode == 0, p.stderr
    for name in names[1:4]:
        assert f"{name} is not job {name[:-len('.parquet')]}'s" in p.stderr, p.stderr
    assert "5 finished before" in p.stderr, p.stderr
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), want)


def test_a_sweep_keeps_the_users_figures(tmp_path):
    _needs_sweep()
    from helpers import grid_spec_text
    spec = tmp_path / "grid.toml"
    spec.write_text(grid_spec_text(trials=1, max_steps=100))
    (tmp_path / "out" / "figures").mkdir(parents=True)
    (tmp_path / "out" / "figures" / "mine.png").write_bytes(b"mine")
    p = _sweep(spec, tmp_path / "out", "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "out" / "figures" / "mine.png").read_bytes() == b"mine"


def test_a_numerical_fault_ends_the_episode_and_says_so():
    # The env returned [nan, nan, 0] and a NaN pose as an ordinary truncation, with nothing in
    # info.
    gym = pytest.importorskip("gymnasium")
    importlib.import_module("unstuck.gym")
    np = pytest.importorskip("numpy")
    scenario = unstuck.Scenario.paper().set("network.synapses[10].weight", 1e308)
    for mode in ("circuit",):  # (the motors mode drives the motors itself: no overflow there)
        env = gym.make("unstuck/Forager-v0", action_mode=mode, scenario=scenario,
                       max_episode_steps=1000)
        obs, info = env.reset(seed=1)
        assert info["fault_step"] == -1
        for _ in range(1000):
            obs, reward, terminated, truncated, info = env.step(np.zeros(2))
            if terminated or truncated:
                break
        assert terminated and not truncated, (mode, info)
        assert info["fault_step"] >= 0 and info["fault_step"] == info["steps"], info
        env.close()
    vec = gym.make_vec("unstuck/Forager-v0", num_envs=2, vectorization_mode="vector_entry_point",
                       action_mode="circuit", scenario=scenario, max_episode_steps=1000)
    vec.reset(seed=1)
    for _ in range(1000):
        _, _, terminated, truncated, info = vec.step(np.zeros((2, 2)))
        if terminated.any() or truncated.any():
            break
    assert terminated.all() and not truncated.any()
    assert (info["fault_step"] >= 0).all()
