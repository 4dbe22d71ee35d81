"""The stasis detector, the cycle detector and the gate as plain vectorised numpy: the test
oracle of `unstuck.DetectorBank`.

`ReferenceBank` has the interface of `unstuck.DetectorBank` and computes the same thing, one
numpy operation per step of the detectors' arithmetic (include/unstuck/detectors.hpp) over all
agents at once, in the same order of operations, so that it gives the same bits. The Python
tests check the bank against it; bench/python/bench_detector_bank.py times it as the baseline.
"""

from __future__ import annotations

import numpy as np

from unstuck import DetectorParams


class ReferenceBank:
    """n_agents independent stasis detectors, cycle detectors and gates, in numpy."""

    def __init__(self, n_agents: int, n_sensors: int, params: DetectorParams | None = None):
        self.params = params if params is not None else DetectorParams()
        self.n_agents = int(n_agents)
        self.n_sensors = int(n_sensors)
        self.k = np.zeros(self.n_agents, dtype=np.int64)  # samples seen since reset
        self.sigma = np.zeros(self.n_agents)
        self.c = np.zeros(self.n_agents)
        shape = (self.n_agents, self.n_sensors)
        self.previous = np.zeros(shape)
        self.tau = np.zeros(shape)
        self.e0 = np.full(shape, np.nan)  # time of the event before the last; NaN = none
        self.e1 = np.full(shape, np.nan)  # time of the last event; NaN = none

    def reset(self, mask: np.ndarray | None = None) -> None:
        m = slice(None) if mask is None else np.asarray(mask, dtype=bool)
        self.k[m] = 0
        self.sigma[m] = 0.0
        self.c[m] = 0.0
        self.previous[m] = 0.0
        self.tau[m] = 0.0
        self.e0[m] = np.nan
        self.e1[m] = np.nan

    def observe(self, sensors: np.ndarray, reward: np.ndarray):
        p = self.params
        s = np.asarray(sensors, dtype=np.float64)
        r = np.asarray(reward, dtype=np.float64)
        first = self.k == 0  # k = 0: nothing happens but taking the sample (and τ = s)
        on = ~first

        # Stasis: rate = Σ_i |s_i − s'_i| / (n·Δt), summed sensor by sensor in order.
        change = np.zeros(self.n_agents)
        for i in range(self.n_sensors):
            change = change + np.abs(s[:, i] - self.previous[:, i])
        rate = change / (float(self.n_sensors) * p.dt)
        grown = np.minimum(1.0, self.sigma + p.k2 * p.dt)
        faded = np.maximum(0.0, self.sigma - p.k1 * p.dt)
        sigma = np.where(r != 0.0, 0.0, np.where(rate < p.tau_s, grown, faded))
        self.sigma = np.where(on, sigma, self.sigma)

        # Cycle: events are upward crossings of τ_i; similar intervals count as hits.
        t = self.k.astype(np.float64) * p.dt
        hits = np.zeros(self.n_agents, dtype=np.int64)
        for i in range(self.n_sensors):
            event = on & (self.previous[:, i] < self.tau[:, i]) & (s[:, i] >= self.tau[:, i])
            with np.errstate(invalid="ignore"):  # NaN (no event yet) compares false
                similar = np.abs((t - self.e1[:, i]) - (self.e1[:, i] - self.e0[:, i])) < p.window
            hits += event & similar
            self.e0[:, i] = np.where(event, self.e1[:, i], self.e0[:, i])
            self.e1[:, i] = np.where(event, t, self.e1[:, i])
            self.tau[:, i] = np.where(
                first, s[:, i], self.tau[:, i] + (p.alpha_tau * p.dt) * (s[:, i] - self.tau[:, i])
            )
        c = np.clip(self.c + p.dt * (-p.k3 + p.k4 * hits.astype(np.float64)), 0.0, 1.0)
        self.c = np.where(on, c, self.c)
        self.previous = s.copy()
        self.k += 1

        # Gate: w_max · min(1, base)^λ, base = c (+ (σ − τ_σ)/(1 − τ_σ) once σ >= τ_σ).
        base = np.where(
            self.sigma >= p.tau_sigma,
            self.c + (self.sigma - p.tau_sigma) / (1.0 - p.tau_sigma),
            self.c,
        )
        base = np.minimum(1.0, base)
        if p.lambda_ == 1.0:
            weight = p.w_max * base
        elif p.lambda_ == 2.0:
            weight = p.w_max * (base * base)
        else:
            weight = p.w_max * np.power(base, p.lambda_)
        gate = np.where(base <= 0.0, 0.0, weight)
        return self.sigma.copy(), self.c.copy(), gate
