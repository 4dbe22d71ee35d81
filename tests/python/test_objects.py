"""The package's objects as Python users expect: inspect.signature and help() on every public
function and method, DetectorParams' replace and copies."""

from __future__ import annotations

import copy
import inspect
import pickle
import pydoc

import pytest

import unstuck

CLASSES = [unstuck.DetectorParams, unstuck.DetectorBank, unstuck.StasisDetector,
           unstuck.CycleDetector, unstuck.Scenario]


def public_callables():
    """Every public function of the package and every public method of its classes."""
    out = []
    for name in unstuck.__all__:
        obj = getattr(unstuck, name)
        if callable(obj) and name != "Scenario":  # Scenario has no constructor: paper(), ...
            out.append((name, obj))
        if isinstance(obj, type) and not issubclass(obj, tuple):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not inspect.isroutine(getattr(obj, attr)):
                    continue
                out.append((f"{name}.{attr}", getattr(obj, attr)))
    return out


def test_no_public_method_is_left_compiled():
    for cls in CLASSES:
        for attr, member in vars(cls).items():
            if not attr.startswith("_"):
                assert type(member).__name__ not in ("nb_func", "nb_method"), (cls, attr)


@pytest.mark.parametrize("name, obj", public_callables(), ids=lambda x: x if isinstance(x, str)
                         else "")
def test_signature_and_help(name, obj):
    sig = inspect.signature(obj)
    text = pydoc.render_doc(obj, renderer=pydoc.plaintext)
    assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
    assert obj.__doc__.strip().splitlines()[0] in text
    if not isinstance(obj, type) or obj in CLASSES:
        assert len(sig.parameters) > 0 or name in {"Scenario.paper", "conditions"}, (name, sig)


def test_signatures_are_the_compiled_ones():
    assert str(inspect.signature(unstuck.gate_weight)) == \
        "(params: 'DetectorParams', sigma: 'float', c: 'float') -> 'float'"
    observe = inspect.signature(unstuck.DetectorBank.observe)
    assert list(observe.parameters) == ["self", "sensors", "reward", "out"]
    assert observe.parameters["out"].kind is inspect.Parameter.KEYWORD_ONLY
    assert observe.parameters["out"].default is None
    params = inspect.signature(unstuck.DetectorParams).parameters
    assert list(params)[-2:] == ["lambda_", "lam"]
    assert params["dt"].default == unstuck.DetectorParams().dt
    assert list(inspect.signature(unstuck.DetectorBank).parameters) == [
        "n_agents", "n_sensors", "params"]
    assert list(inspect.signature(unstuck.Scenario.arena).parameters) == ["family", "seed"]
    run = inspect.signature(unstuck.run)
    assert run.return_annotation in (unstuck.RunResult, "RunResult")
    # The wrappers pass everything on: the compiled function's results and errors.
    assert unstuck.gate_weight(unstuck.DetectorParams(), 1.0, 0.0) == 8.0
    with pytest.raises(ValueError, match="^sigma"):
        unstuck.gate_weight(unstuck.DetectorParams(), 2.0, 0.0)


def test_params_replace_and_copies():
    p = unstuck.DetectorParams(k1=0.3, lambda_=1.5)
    q = p.replace(k1=0.1, tau_sigma=0.2)
    assert (q.k1, q.tau_sigma, q.lambda_, q.dt) == (0.1, 0.2, 1.5, p.dt)
    assert p.k1 == 0.3  # unchanged
    assert p.replace() == p and p.replace(lam=1.5) == p
    assert p.__replace__(k2=0.5) == p.replace(k2=0.5)
    if hasattr(copy, "replace"):  # Python >= 3.13
        assert copy.replace(p, k2=0.5) == p.replace(k2=0.5)
    for other in (copy.copy(p), copy.deepcopy(p), pickle.loads(pickle.dumps(p))):
        assert other == p and other is not p


def test_copies_of_the_detectors_continue_bit_for_bit():
    import numpy as np
    rng = np.random.default_rng(3)
    # A stream that moves, holds still and oscillates, so that every level is in play.
    t = np.arange(400)[:, None, None]
    stream = np.where(t % 97 < 40, 0.0, np.sin(t * 0.7 + np.arange(3)))
    stream = np.ascontiguousarray(np.broadcast_to(stream, (400, 5, 3)) + 0.0)
    reward = (rng.random((400, 5)) < 0.01).astype(np.float64)
    bank = unstuck.DetectorBank(5, 3)
    one = [(unstuck.StasisDetector(3), unstuck.CycleDetector(3)) for _ in range(5)]
    for k in range(150):
        bank.observe(stream[k], reward[k])
        for a, (s, c) in enumerate(one):
            s.observe(stream[k, a], float(reward[k, a]))
            c.observe(stream[k, a])
    copies = [copy.copy(bank), copy.deepcopy(bank), pickle.loads(pickle.dumps(bank))]
    one_copies = [(copy.deepcopy(s), copy.copy(c)) for s, c in one]
    one_copies += [(pickle.loads(pickle.dumps(s)), pickle.loads(pickle.dumps(c))) for s, c in one]
    one = one + [(copy.deepcopy(s), copy.deepcopy(c)) for s, c in one]  # a twin for each copy
    for k in range(150, 400):
        want = bank.observe(stream[k], reward[k])
        for other in copies:
            got = other.observe(stream[k], reward[k])
            assert all(np.array_equal(w.view(np.uint64), g.view(np.uint64))
                       for w, g in zip(want, got))
        for i, ((s, c), (s2, c2)) in enumerate(zip(one, one_copies)):
            a = i % 5  # the first five copy, the next five pickle, each against its own twin
            assert s.observe(stream[k, a], float(reward[k, a])) == \
                s2.observe(stream[k, a], float(reward[k, a]))
            assert c.observe(stream[k, a]) == c2.observe(stream[k, a])
    # A copy is independent: resetting it leaves the original as it was.
    before = bank.stasis.copy()
    copies[0].reset()
    assert np.array_equal(bank.stasis, before) and not copies[0].samples.any()


def test_pickles_keep_the_constants_and_refuse_a_state_of_another_shape():
    import numpy as np
    p = unstuck.DetectorParams(k1=0.3, dt=0.05)
    bank = unstuck.DetectorBank(9, 2, p)
    x = np.ascontiguousarray(np.random.default_rng(1).random((9, 2)))
    for _ in range(30):
        bank.observe(x, np.zeros(9))
    again = pickle.loads(pickle.dumps(bank))
    assert again.params == p and (again.n_agents, again.n_sensors) == (9, 2)
    assert np.array_equal(again.samples, bank.samples)
    detector = unstuck.StasisDetector(2, p)
    state = detector.__getstate__()
    params, n, fields = state
    fields = dict(fields, previous=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="stasis.previous: expected 2 values"):
        unstuck.StasisDetector.__new__(unstuck.StasisDetector).__setstate__((params, n, fields))
    fields = dict(state[2], sigma=2.0)
    with pytest.raises(ValueError, match="stasis.sigma"):
        unstuck.StasisDetector.__new__(unstuck.StasisDetector).__setstate__((params, n, fields))


def test_a_pickle_of_fitted_constants_keeps_the_recurrence_detectors():
    import numpy as np
    rng = np.random.default_rng(2)
    normal = np.cumsum(rng.normal(size=(20000, 3)), axis=0) * 0.01
    fitted, report = unstuck.fit_detectors(normal, dt=0.1, detection_time=30.0)
    # The fit sets the recurrence detector's constants, which Python does not show: equality
    # compares them, so a pickle that dropped them would differ from the fitted constants.
    shown = unstuck.DetectorParams(**{k: getattr(fitted, k) for k in (
        "dt", "k1", "k2", "tau_s", "alpha_tau", "k3", "k4", "window", "w_max", "tau_sigma",
        "lambda_")})
    assert shown != fitted
    again = pickle.loads(pickle.dumps(fitted))
    assert again == fitted
    assert pickle.loads(pickle.dumps(unstuck.DetectorParams())) == unstuck.DetectorParams()
