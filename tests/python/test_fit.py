"""unstuck.fit_detectors: the C++ fit (docs/spec/fitting.md) on numpy arrays.

Known answers on synthetic streams: normal running stays within the budget on a recording the
fit never saw (through DetectorBank, the detectors Python users run), a stream that stops is
flagged within the detection time, a budget that cannot be reached warns FitWarning with the
figure, and bad arguments raise the right exception naming them.
"""

import warnings

import numpy as np
import pytest

import unstuck

DT = 0.1
DETECTION = 60.0


def walk(steps, sensors, seed):
    rng = np.random.default_rng(seed)
    return np.cumsum(0.01 * rng.standard_normal((steps, sensors)), axis=0)


def noise(steps, sensors, seed):
    return np.random.default_rng(seed).standard_normal((steps, sensors))


def bank_flags(params, sensors, level=0.5):
    """Per step: whether the stasis or the cyclic level of a one-agent DetectorBank is above
    level."""
    bank = unstuck.DetectorBank(1, sensors.shape[1], params)
    flags = np.zeros(len(sensors), dtype=bool)
    reward = np.zeros(1)
    for k, row in enumerate(sensors):
        stasis, cyclic, _ = bank.observe(np.ascontiguousarray(row[None, :]), reward)
        flags[k] = stasis[0] > level or cyclic[0] > level
    return flags


@pytest.mark.parametrize("make", [walk, noise])
def test_normal_running_stays_within_the_budget_on_an_unseen_recording(make):
    params, report = unstuck.fit_detectors(make(100_000, 3, 1), dt=DT, detection_time=DETECTION)
    assert report.reached, report.message
    assert report.held_out["any"]["rate"] <= 0.01
    assert report.held_out["any"]["low"] <= report.held_out["any"]["rate"]
    assert report.held_out["any"]["high"] >= report.held_out["any"]["rate"]
    assert params.dt == DT
    fresh = make(60_000, 3, 2)
    assert bank_flags(params, fresh).mean() <= 0.01
    # The forager's defaults on the same stream: the alarm that never stops.
    assert bank_flags(unstuck.DetectorParams(dt=DT), fresh).mean() > 0.5


def test_a_stream_that_stops_is_flagged_within_the_detection_time():
    normal = walk(100_000, 3, 1)
    params, _ = unstuck.fit_detectors(normal, dt=DT, detection_time=DETECTION)
    stream = np.vstack([normal[:5_000], np.repeat(normal[4_999:5_000], 1_000, axis=0)])
    flags = bank_flags(params, stream)
    first = np.flatnonzero(flags[5_000:])
    assert first.size > 0
    assert first[0] * DT <= DETECTION


def test_several_recordings_with_rewards():
    recordings = [walk(40_000, 2, s) for s in (1, 2, 3)]
    rewards = [np.zeros(40_000), None, np.zeros(40_000)]
    params, report = unstuck.fit_detectors(recordings, rewards, dt=DT, detection_time=DETECTION)
    # Of three recordings the last round(0.3 * 3) = 1 is held out whole.
    assert report.training["any"]["steps"] == 2 * 40_000
    assert report.held_out["any"]["steps"] == 40_000
    assert set(report.recurrence) == {
        "slots", "stride", "lag", "tolerance", "excursion", "growth", "decay"}
    assert params.tau_sigma == 0.5


def test_a_budget_out_of_reach_warns_with_the_figure():
    # A walk that stands still for 200 s of every 1,000 s: longer than the detection time.
    v = walk(100_000, 3, 1)
    for start in range(8_000, 100_000, 10_000):
        v[start:start + 2_000] = v[start - 1]
    with pytest.warns(unstuck.FitWarning, match=r"stasis detector flags [0-9.]+ %"):
        _, report = unstuck.fit_detectors(v, dt=DT, detection_time=DETECTION)
    assert not report.reached
    assert report.training["stasis"]["rate"] > 0.01


def test_a_reachable_budget_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        unstuck.fit_detectors(walk(50_000, 2, 4), dt=DT, detection_time=DETECTION)


def test_bad_arguments_name_what_was_wrong():
    v = walk(2_000, 3, 1)
    with pytest.raises(TypeError, match="detection_time: expected a time in seconds"):
        unstuck.fit_detectors(v, dt=DT)
    with pytest.raises(ValueError, match="false_alarm_rate: expected a value in"):
        unstuck.fit_detectors(v, dt=DT, detection_time=10.0, false_alarm_rate=0.0)
    with pytest.raises(ValueError, match="sensors: expected a 2-D array"):
        unstuck.fit_detectors(v[:, 0], dt=DT, detection_time=10.0)
    with pytest.raises(ValueError, match=r"reward: expected one reward per step \(2000\), got 5"):
        unstuck.fit_detectors(v, np.zeros(5), dt=DT, detection_time=10.0)
    with pytest.raises(ValueError, match=r"sensors\[1\]: expected 3 sensors"):
        unstuck.fit_detectors([v, v[:, :2]], dt=DT, detection_time=10.0)
    bad = v.copy()
    bad[17, 2] = np.nan
    with pytest.raises(ValueError, match="recording 0, step 17, sensor 2: expected a finite"):
        unstuck.fit_detectors(bad, dt=DT, detection_time=10.0)
    with pytest.raises(TypeError, match="sensors: expected an array of numbers"):
        unstuck.fit_detectors("not an array", dt=DT, detection_time=10.0)
