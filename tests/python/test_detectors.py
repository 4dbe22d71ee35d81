"""unstuck's detectors on numpy arrays: DetectorBank against `unstuck detect`, the one-agent
classes and the numpy spec, bit for bit; its refusals of bad input; resets; determinism."""

from __future__ import annotations

import csv
import pathlib
import pickle
import re
import subprocess
import threading

import numpy as np
import pytest

import unstuck
from reference import ReferenceBank

from conftest import REPO
from helpers import bits, streams

FIELDS = ["dt", "k1", "k2", "tau_s", "alpha_tau", "k3", "k4", "window", "w_max", "tau_sigma",
          "lambda_"]

# Constants other than the defaults, so that a test also sees every constant being passed.
OTHER = dict(dt=0.05, k1=0.3, k2=0.5, tau_s=0.004, alpha_tau=0.5, k3=0.01, k4=0.7, window=0.4,
             w_max=3.5, tau_sigma=0.3, lambda_=1.5)


def run_bank(params, samples, n_agents, n_sensors):
    bank = unstuck.DetectorBank(n_agents, n_sensors, params)
    out = [bank.observe(s, r) for s, r in samples]
    return [np.stack([o[i] for o in out]) for i in range(3)]  # (steps, agents) each


# ---- Parameters ---------------------------------------------------------------------------------

def header_defaults() -> dict[str, float]:
    """The defaults written in include/unstuck/detectors.hpp."""
    text = (REPO / "include/unstuck/detectors.hpp").read_text()
    found = dict(re.findall(r"double (\w+) = ([0-9.e+-]+);", text))
    found["lambda_"] = found.pop("lambda")
    return {k: float(v) for k, v in found.items()}


def test_params_defaults_are_the_cpp_defaults():
    p = unstuck.DetectorParams()
    defaults = header_defaults()
    for field in FIELDS:
        assert getattr(p, field) == defaults[field], field


def test_params_are_keyword_only_immutable_and_round_trip():
    p = unstuck.DetectorParams(**OTHER)
    for field, value in OTHER.items():
        assert getattr(p, field) == value
    with pytest.raises(TypeError):
        unstuck.DetectorParams(0.1)
    with pytest.raises(AttributeError):
        p.k1 = 0.2
    assert pickle.loads(pickle.dumps(p)) == p
    assert eval(repr(p), {"DetectorParams": unstuck.DetectorParams}) == p
    assert p != unstuck.DetectorParams()
    assert p != "not params"
    assert hash(p) == hash(unstuck.DetectorParams(**OTHER))


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("dt", 0.0, "dt: expected a finite value > 0, got 0"),
        ("dt", float("nan"), "dt: expected a finite value > 0, got nan"),
        ("k1", -1.0, "k1: expected a finite value >= 0, got -1"),
        ("k2", float("inf"), "k2: expected a finite value >= 0, got inf"),
        ("tau_s", -0.5, "tau_s: expected a finite value >= 0, got -0.5"),
        ("alpha_tau", 20.0, "alpha_tau: expected a value with 0 <= alpha_tau*dt <= 1, got 20"),
        ("k3", -1e-9, "k3: expected a finite value >= 0, got -1e-09"),
        ("k4", -2.0, "k4: expected a finite value >= 0, got -2"),
        ("window", 0.0, "window: expected a finite value > 0, got 0"),
        ("w_max", -1.0, "w_max: expected a finite value >= 0, got -1"),
        ("tau_sigma", 1.0, "tau_sigma: expected a value in [0, 1), got 1"),
        ("lambda_", 0.0, "lambda_: expected a finite value > 0, got 0"),
        ("lam", 0.0, "lambda_: expected a finite value > 0, got 0"),
    ],
)
def test_invalid_constant_is_a_value_error_naming_it(field, value, message):
    with pytest.raises(ValueError) as e:
        unstuck.DetectorParams(**{field: value})
    assert str(e.value) == message


def test_unknown_constant_is_a_type_error():
    with pytest.raises(TypeError, match=r"^DetectorParams: unknown constant 'lambd'"):
        unstuck.DetectorParams(lambd=2.0)


def test_lam_is_an_alias_of_lambda_():
    # The scenario's name (detectors.gate.lambda, lambda_ in Python) and the old one agree.
    p = unstuck.DetectorParams(lam=1.5)
    assert p == unstuck.DetectorParams(lambda_=1.5) and p.lam == p.lambda_ == 1.5
    assert "lambda_=1.5" in repr(p)
    with pytest.raises(TypeError, match="lambda_ and its alias lam"):
        unstuck.DetectorParams(lam=1.5, lambda_=1.5)
    gate = unstuck.Scenario.paper().set("detectors.gate.lambda", 1.5)
    assert "lambda = 1.5" in gate.to_toml()


# ---- Bit equality -------------------------------------------------------------------------------

def detect_cli(binary: pathlib.Path, tmp: pathlib.Path, params, sensors: np.ndarray,
               reward: np.ndarray) -> np.ndarray:
    """`unstuck detect` on one agent's stream; returns its (steps, 3) stasis, cyclic, gate."""
    src = tmp / "stream.csv"
    with src.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow([f"s{i}" for i in range(sensors.shape[1])] + ["reward"])
        for row, r in zip(sensors, reward):
            w.writerow([repr(float(x)) for x in row] + [repr(float(r))])
    flags = []
    for field in FIELDS:
        flag = "--lambda" if field == "lambda_" else "--" + field.replace("_", "-")
        flags += [flag, repr(getattr(params, field))]
    out = tmp / "levels.csv"
    subprocess.run([str(binary), "detect", str(src), "--output", str(out), *flags], check=True,
                   capture_output=True, timeout=60)
    with out.open() as f:
        rows = list(csv.DictReader(f))
    assert [int(r["step"]) for r in rows] == list(range(len(reward)))
    return np.array([[float(r["stasis"]), float(r["cyclic"]), float(r["gate"])] for r in rows])


@pytest.mark.parametrize("params", [unstuck.DetectorParams(), unstuck.DetectorParams(**OTHER)],
                         ids=["defaults", "other"])
def test_bank_rows_are_the_bits_of_unstuck_detect(unstuck_bin, tmp_path, params):
    n, m = 4, 3
    samples = streams(n, m, 700, seed=11, tau_s=params.tau_s, dt=params.dt)
    stasis, cyclic, gate = run_bank(params, samples, n, m)
    assert cyclic.max() > 0 and stasis.max() > 0 and gate.max() > 0  # not a vacuous stream
    for a in range(n):
        levels = detect_cli(unstuck_bin, tmp_path, params,
                            np.stack([s[a] for s, _ in samples]),
                            np.array([r[a] for _, r in samples]))
        for i, mine in enumerate((stasis, cyclic, gate)):
            np.testing.assert_array_equal(bits(mine[:, a]), bits(levels[:, i]),
                                          err_msg=f"agent {a}, output {i}")


@pytest.mark.parametrize("n_sensors", [1, 2, 3, 5])
@pytest.mark.parametrize("params", [unstuck.DetectorParams(), unstuck.DetectorParams(**OTHER),
                                    unstuck.DetectorParams(lambda_=1.0, k2=0.5)],
                         ids=["defaults", "other", "lam1"])
def test_bank_rows_are_the_bits_of_the_one_agent_classes(n_sensors, params):
    n = 7
    samples = streams(n, n_sensors, 500, seed=n_sensors, tau_s=params.tau_s, dt=params.dt)
    stasis, cyclic, gate = run_bank(params, samples, n, n_sensors)
    for a in range(n):
        sd, cd = unstuck.StasisDetector(n_sensors, params), unstuck.CycleDetector(n_sensors, params)
        for k, (s, r) in enumerate(samples):
            sigma = sd.observe(s[a], float(r[a]))
            c = cd.observe(s[a])
            assert bits(stasis[k, a]) == bits(sigma)
            assert bits(cyclic[k, a]) == bits(c)
            assert bits(gate[k, a]) == bits(unstuck.gate_weight(params, sigma, c))


@pytest.mark.parametrize("n_sensors", [1, 3, 4])
def test_bank_is_the_bits_of_the_numpy_spec_through_resets(n_sensors):
    n = 33
    params = unstuck.DetectorParams(k2=0.5)
    bank, ref = unstuck.DetectorBank(n, n_sensors, params), ReferenceBank(n, n_sensors, params)
    rng = np.random.default_rng(5)
    for k, (s, r) in enumerate(streams(n, n_sensors, 600, seed=3)):
        if k % 97 == 50:
            mask = rng.random(n) < 0.3
            bank.reset(mask)
            ref.reset(mask)
        for mine, spec in zip(bank.observe(s, r), ref.observe(s, r)):
            np.testing.assert_array_equal(bits(mine), bits(spec), err_msg=f"step {k}")


# ---- Bad input ----------------------------------------------------------------------------------

GOOD_S = np.zeros((4, 3))
GOOD_R = np.zeros(4)


@pytest.mark.parametrize(
    "sensors, reward, error, message",
    [
        (GOOD_S.astype(np.float32), GOOD_R, TypeError,
         r"^sensors: expected a C-contiguous numpy array of float64 with shape \(4, 3\), "
         r"got dtype float32"),
        (GOOD_S.astype(np.int64), GOOD_R, TypeError, r"^sensors: .* got dtype int64"),
        (GOOD_S.tolist(), GOOD_R, TypeError, r"^sensors: .* got list$"),
        (GOOD_S, [0.0] * 4, TypeError, r"^reward: .* with shape \(4,\), got list$"),
        (GOOD_S, GOOD_R.astype(">f8"), TypeError, r"^reward: .* got dtype >f8"),
        (np.zeros((4, 2)), GOOD_R, ValueError, r"^sensors: expected shape \(4, 3\), got \(4, 2\)$"),
        (np.zeros(12), GOOD_R, ValueError, r"^sensors: expected shape \(4, 3\), got \(12,\)$"),
        (np.zeros((3, 4)).T, GOOD_R, ValueError, r"^sensors: .* not C-contiguous"),
        (np.zeros((8, 3))[::2], GOOD_R, ValueError, r"^sensors: .* not C-contiguous"),
        (GOOD_S, np.zeros(5), ValueError, r"^reward: expected shape \(4,\), got \(5,\)$"),
        (GOOD_S, np.zeros((4, 1)), ValueError, r"^reward: expected shape \(4,\), got \(4, 1\)$"),
    ],
)
def test_wrong_array_is_refused_naming_it(sensors, reward, error, message):
    bank = unstuck.DetectorBank(4, 3)
    with pytest.raises(error, match=message):
        bank.observe(sensors, reward)
    assert bank.samples.tolist() == [0.0] * 4  # nothing was observed


def test_value_that_is_not_finite_is_named_and_changes_nothing():
    params = unstuck.DetectorParams()
    samples = streams(5, 3, 200, seed=2)
    bank, clean = unstuck.DetectorBank(5, 3, params), unstuck.DetectorBank(5, 3, params)
    for k, (s, r) in enumerate(samples):
        if k % 40 == 39:
            bad = s.copy()
            bad[3, 1] = np.nan
            with pytest.raises(ValueError, match=r"^sensors\[3, 1\]: expected a finite value, got nan$"):
                bank.observe(bad, r)
            bad_r = r.copy()
            bad_r[4] = -np.inf
            with pytest.raises(ValueError, match=r"^reward\[4\]: expected a finite value, got -inf$"):
                bank.observe(s, bad_r)
        for a, b in zip(bank.observe(s, r), clean.observe(s, r)):
            np.testing.assert_array_equal(bits(a), bits(b))


def test_out_arrays_are_written_and_returned():
    bank, fresh = unstuck.DetectorBank(4, 3), unstuck.DetectorBank(4, 3)
    out = (np.full(4, -1.0), np.full(4, -1.0), np.full(4, -1.0))
    for s, r in streams(4, 3, 50, seed=9):
        got = bank.observe(s, r, out=out)
        assert all(g is o for g, o in zip(got, out))
        for a, b in zip(out, fresh.observe(s, r)):
            np.testing.assert_array_equal(bits(a), bits(b))


@pytest.mark.parametrize(
    "out, error, message",
    [
        ([np.zeros(4)] * 3, TypeError, r"^out: expected a tuple of 3 arrays"),
        ((np.zeros(4), np.zeros(4)), TypeError, r"^out: expected a tuple of 3 arrays"),
        ((np.zeros(4), np.zeros(4), np.zeros(5)), ValueError, r"^out\[2\]: expected shape \(4,\)"),
        ((np.zeros(4, np.float32), np.zeros(4), np.zeros(4)), TypeError, r"^out\[0\]: .*float32"),
        ((np.zeros(4),) * 3, ValueError, r"^out: expected three distinct arrays$"),
    ],
)
def test_bad_out_is_refused(out, error, message):
    with pytest.raises(error, match=message):
        unstuck.DetectorBank(4, 3).observe(GOOD_S, GOOD_R, out=out)


def test_read_only_out_is_refused():
    ro = np.zeros(4)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match=r"^out\[1\]: expected a writable array"):
        unstuck.DetectorBank(4, 3).observe(GOOD_S, GOOD_R, out=(np.zeros(4), ro, np.zeros(4)))


def test_read_only_inputs_are_accepted():
    s, r = GOOD_S.copy(), GOOD_R.copy()
    s.flags.writeable = False
    r.flags.writeable = False
    unstuck.DetectorBank(4, 3).observe(s, r)


@pytest.mark.parametrize(
    "args, message",
    [((0, 3), r"^n_agents: expected at least 1 agent, got 0$"),
     ((3, 0), r"^n_sensors: expected at least 1 sensor, got 0$"),
     ((-2, 3), r"^n_agents: expected at least 1 agent, got -2$")],
)
def test_bad_sizes_are_refused(args, message):
    with pytest.raises(ValueError, match=message):
        unstuck.DetectorBank(*args)


def test_params_must_be_detector_params():
    with pytest.raises(TypeError):
        unstuck.DetectorBank(2, 2, {"k1": 0.1})


# ---- Reset --------------------------------------------------------------------------------------

def test_mask_reset_restarts_those_agents_only():
    params = unstuck.DetectorParams(k2=0.5)
    n, m = 6, 3
    samples = streams(n, m, 400, seed=4)
    bank = unstuck.DetectorBank(n, m, params)
    for s, r in samples[:200]:
        bank.observe(s, r)
    before = bank.samples
    mask = np.array([True, False, False, True, False, True])
    bank.reset(mask)
    np.testing.assert_array_equal(bank.samples, np.where(mask, 0.0, before))
    np.testing.assert_array_equal(bank.stasis[mask], 0.0)
    np.testing.assert_array_equal(bank.cyclic[mask], 0.0)
    # The reset agents are as new ones that see the stream from step 200; the others go on.
    fresh, whole = unstuck.DetectorBank(n, m, params), unstuck.DetectorBank(n, m, params)
    for s, r in samples[:200]:
        whole.observe(s, r)
    for s, r in samples[200:]:
        got, new, old = bank.observe(s, r), fresh.observe(s, r), whole.observe(s, r)
        for g, a, b in zip(got, new, old):
            np.testing.assert_array_equal(bits(g[mask]), bits(a[mask]))
            np.testing.assert_array_equal(bits(g[~mask]), bits(b[~mask]))
    bank.reset()
    assert bank.samples.tolist() == [0.0] * n


@pytest.mark.parametrize(
    "mask, error, message",
    [(np.zeros(6), TypeError, r"^mask: expected a C-contiguous numpy array of bool with shape \(6,\), got dtype float64"),
     (np.zeros(6, dtype=np.int8), TypeError, r"^mask: .*got dtype int8"),
     ([True] * 6, TypeError, r"^mask: .*got list$"),
     (np.zeros(5, dtype=bool), ValueError, r"^mask: expected shape \(6,\), got \(5,\)$"),
     (np.zeros(12, dtype=bool)[::2], ValueError, r"^mask: .*not C-contiguous")],
)
def test_bad_mask_is_refused(mask, error, message):
    bank = unstuck.DetectorBank(6, 2)
    bank.observe(np.zeros((6, 2)), np.zeros(6))
    with pytest.raises(error, match=message):
        bank.reset(mask)
    assert bank.samples.tolist() == [1.0] * 6


# ---- Determinism --------------------------------------------------------------------------------

def test_same_stream_same_bits_across_banks_and_threads():
    n, m = 300, 3
    samples = streams(n, m, 300, seed=21)
    expected = run_bank(unstuck.DetectorParams(), samples, n, m)
    results = [None] * 4

    def work(i):
        results[i] = run_bank(unstuck.DetectorParams(), samples, n, m)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got in results:
        for a, b in zip(got, expected):
            np.testing.assert_array_equal(bits(a), bits(b))


def test_one_bank_shared_by_threads_stays_consistent():
    # observe() runs without the GIL; the bank's lock keeps concurrent calls whole, so after
    # the same number of identical samples every agent has the same state.
    n = 64
    bank = unstuck.DetectorBank(n, 3)
    s, r = np.ones((n, 3)), np.zeros(n)

    def work():
        for _ in range(200):
            bank.observe(s, r)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert bank.samples.tolist() == [800.0] * n
    single = unstuck.StasisDetector(3)
    for _ in range(800):
        single.observe([1.0, 1.0, 1.0], 0.0)
    np.testing.assert_array_equal(bank.stasis, single.level)


# ---- One agent ----------------------------------------------------------------------------------

def test_one_agent_classes_take_arrays_lists_and_tuples_alike():
    params = unstuck.DetectorParams(k2=0.5)
    a, b, c = (unstuck.StasisDetector(2, params) for _ in range(3))
    ca, cb = unstuck.CycleDetector(2, params), unstuck.CycleDetector(2, params)
    for k in range(60):
        x = [float(k // 20), np.sin(k / 3.0) if k > 40 else 0.0]
        assert a.observe(np.array(x), 0.0) == b.observe(x, 0.0) == c.observe(tuple(x), 0.0)
        assert ca.observe(np.array(x)) == cb.observe(x)
    assert a.level > 0 and ca.samples == 60 and ca.thresholds.shape == (2,)
    a.reset()
    assert a.level == 0.0 and a.last_rate == 0.0


@pytest.mark.parametrize(
    "sample, error, message",
    [([1.0], ValueError, r"^sensors: expected 2 values, got 1$"),
     ([1.0, "x"], TypeError, r"^sensors\[1\]: expected a number, got str$"),
     (np.zeros(2, np.float32), TypeError, r"^sensors: .*float32"),
     (np.zeros(3), ValueError, r"^sensors: expected shape \(2,\), got \(3,\)$"),
     ([1.0, float("nan")], ValueError, r"^sensor 1: expected a finite value, got nan$")],
)
def test_one_agent_bad_sample_is_refused(sample, error, message):
    with pytest.raises(error, match=message):
        unstuck.StasisDetector(2).observe(sample, 0.0)
    with pytest.raises(error, match=message):
        unstuck.CycleDetector(2).observe(sample)


def test_one_agent_bad_reward_sizes_and_levels_are_refused():
    with pytest.raises(ValueError, match=r"^reward: expected a finite value, got inf$"):
        unstuck.StasisDetector(2).observe([0.0, 0.0], float("inf"))
    with pytest.raises(ValueError, match=r"^n_sensors: expected at least 1 sensor, got 0$"):
        unstuck.CycleDetector(0)
    p = unstuck.DetectorParams()
    with pytest.raises(ValueError, match=r"^sigma: expected a value in \[0, 1\], got 1.5$"):
        unstuck.gate_weight(p, 1.5, 0.0)
    with pytest.raises(ValueError, match=r"^c: expected a value in \[0, 1\], got nan$"):
        unstuck.gate_weight(p, 0.0, float("nan"))


def test_gate_weight_follows_the_spec():
    p = unstuck.DetectorParams(w_max=8.0, tau_sigma=0.5, lambda_=2.0)
    assert unstuck.gate_weight(p, 0.0, 0.0) == 0.0
    assert unstuck.gate_weight(p, 0.4, 0.25) == 8.0 * 0.25 ** 2  # below tau_sigma: c alone
    assert unstuck.gate_weight(p, 0.75, 0.0) == 8.0 * 0.5 ** 2  # (0.75 - 0.5) / 0.5
    assert unstuck.gate_weight(p, 1.0, 0.5) == 8.0  # base capped at 1


def test_import_unstuck_does_not_import_gymnasium():
    code = "import sys, unstuck; assert 'gymnasium' not in sys.modules, 'gymnasium imported'"
    subprocess.run([__import__("sys").executable, "-c", code], check=True, timeout=60)


def test_typing_stub_matches_the_module():
    import ast
    import importlib.resources

    root = importlib.resources.files("unstuck")
    assert (root / "py.typed").is_file()
    tree = ast.parse((root / "_unstuck.pyi").read_text())
    stubbed = {node.name: node for node in tree.body
               if isinstance(node, (ast.ClassDef, ast.FunctionDef))
               and not node.name.startswith("_")}
    assert set(stubbed) == {"DetectorParams", "DetectorBank", "StasisDetector", "CycleDetector",
                            "gate_weight", "Scenario", "run", "FitReport", "fit_detectors",
                            "detector_levels"}
    for name, node in stubbed.items():
        if isinstance(node, ast.ClassDef):
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            public = {m for m in vars(getattr(unstuck, name)) if not m.startswith("_")}
            assert public <= members, (name, public - members)
    observe = next(n for n in stubbed["DetectorBank"].body
                   if isinstance(n, ast.FunctionDef) and n.name == "observe")
    assert [a.arg for a in observe.args.args] == ["self", "sensors", "reward"]
    assert [a.arg for a in observe.args.kwonlyargs] == ["out"]
    init = next(n for n in stubbed["DetectorParams"].body
                if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    assert [a.arg for a in init.args.kwonlyargs] == FIELDS + ["lam"]


def test_bank_kernel_names_the_code_this_cpu_runs():
    """`kernel` is read-only and says which code observe() runs: on an x86-64 Linux build (GCC,
    the native code compiled in) the CPU's flags decide it, as the C++ side's check does."""
    import platform

    bank = unstuck.DetectorBank(5, 3)
    assert bank.kernel in ("avx512", "avx2", "baseline")
    with pytest.raises(AttributeError):
        bank.kernel = "baseline"
    cpuinfo = pathlib.Path("/proc/cpuinfo")
    if platform.machine() not in ("x86_64", "AMD64") or not cpuinfo.exists():
        return
    flags = set()
    for line in cpuinfo.read_text().splitlines():
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            break
    expected = ("avx512" if {"avx512f", "avx512dq", "avx512vl"} <= flags
                else "avx2" if "avx2" in flags else "baseline")
    assert bank.kernel == expected
    assert unstuck.DetectorBank(4096, 3).kernel == expected  # any size: the same choice
