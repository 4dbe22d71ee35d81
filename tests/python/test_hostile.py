"""Hostile input through the Python package: what crashed the interpreter, ate the machine's
memory or went through in silence is refused with the exception that names the argument, under
the limits the CLI applies too (unstuck/limits.hpp, exposed as unstuck._unstuck._limits)."""

from __future__ import annotations

import importlib
import pathlib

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
