"""Section 4 of the paper end to end: the three controllers on identical noise paths.

Each controller's run builds its noise from the same seed (SeedSequence(seed).spawn(2)[0]), so
the Wiener increments are bit-identical across `probability_gain`, `backstepping` and `pid`; the
Bernoulli gate has its own stream (spawn(2)[1]) and does not shift the noise. All `runs` paths
are simulated at once as arrays of shape (runs,). Path 0 is recorded for the CSVs and figures;
the metrics cover every path.

Loop order at t_k: the controller reads y = l1(t_k) and the observer state, u_k is applied over
[t_k, t_k + dt), then the observer (exact ZOH) and the plant (Euler-Maruyama) advance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control import (PID, Backstepping, ConstantP, HighGainObserver, PiecewiseLinearP,
                       ProbabilityGain, RandomUniformP, synthesise)
from ..control.synthesis import Gains
from .metrics import MetricAccumulator
from .plant import PaperPlant, WienerIncrements

CONTROLLERS = ("probability_gain", "backstepping", "pid")
COLUMNS = ("t", "l1", "l2", "l1_hat", "l2_hat", "u", "xi", "P")


def gains_for(sc: dict) -> Gains:
    s, o = sc["synthesis"], sc["observer"]
    return synthesise(s["Cf"], s["Cg"], o["K1"], o["K2"], o["H"], s["l1_sq"])


def schedule_for(pg: dict):
    if pg["schedule"] == "constant":
        return ConstantP(pg["P"])
    if pg["schedule"] == "table":
        return PiecewiseLinearP(pg["table_t"], pg["table_P"])
    return RandomUniformP(pg["P1"], pg["P2"])


class _Ungated:
    """Backstepping with xi = 1 (Section 4.2), optionally saturated."""

    def __init__(self, law: Backstepping, u_max: float):
        self.law, self.u_max = law, u_max
        self.xi = self.P = 1.0

    def __call__(self, t, y, obs):
        return _clip(self.law.control(obs.l1_hat, obs.l2_hat), self.u_max)


class _Gated(_Ungated):
    """u = (K0 + xi Ku) u_bs, then the optional actuator limit."""

    def __init__(self, law: Backstepping, gate: ProbabilityGain, u_max: float):
        super().__init__(law, u_max)
        self.gate = gate

    def __call__(self, t, y, obs):
        u = self.gate.step(t, self.law.control(obs.l1_hat, obs.l2_hat))
        self.xi, self.P = self.gate.xi, self.gate.P
        return _clip(u, self.u_max)


class _PIDLaw:
    def __init__(self, pid: PID, dt: float):
        self.pid, self.dt = pid, dt
        self.xi = self.P = 1.0

    def __call__(self, t, y, obs):
        return self.pid.step(y, self.dt)


def _clip(u, u_max):
    return np.clip(u, -u_max, u_max) if u_max > 0 else u


def make_law(name: str, sc: dict, gains: Gains, gate_rng: np.random.Generator):
    H, u_max = sc["observer"]["H"], sc["simulation"]["u_max"]
    bs = Backstepping(H, gains.b1, gains.b2, sc["backstepping"]["beta"])
    if name == "backstepping":
        return _Ungated(bs, u_max)
    if name == "probability_gain":
        pg = sc["probability_gain"]
        gate = ProbabilityGain(pg["K0"], pg["Ku"], schedule_for(pg), pg["period"], gate_rng)
        return _Gated(bs, gate, u_max)
    if name == "pid":
        p = sc["pid"]
        return _PIDLaw(PID(p["kp"], p["ki"], p["kd"], p["u_max"], p["derivative_tau"]),
                       sc["simulation"]["dt"])
    raise ValueError(f"unknown controller {name!r} (known: {', '.join(CONTROLLERS)})")


@dataclass
class RunResult:
    name: str
    metrics: dict          # metric name -> array (runs,)
    trajectory: dict       # column -> array (records,), path 0
    runs: int


def simulate(name: str, sc: dict, seed: int, runs: int, gains: Gains | None = None,
             progress=None) -> RunResult:
    """Run one controller on `runs` paths; `progress(fraction)` is called about 20 times."""
    gains = gains or gains_for(sc)
    sim, pl, ob = sc["simulation"], sc["plant"], sc["observer"]
    dt = sim["dt"]
    n_steps = round(sim["duration"] / dt)
    every = round(sim["record_dt"] / dt)
    noise_ss, gate_ss = np.random.SeedSequence(seed).spawn(2)
    plant = PaperPlant(pl["coefficient"], pl["noise_scale"])
    noise = WienerIncrements(np.random.default_rng(noise_ss), runs, dt)
    law = make_law(name, sc, gains, np.random.default_rng(gate_ss))
    obs = HighGainObserver(ob["H"], ob["K1"], ob["K2"],
                           np.full(runs, ob["initial"][0]), np.full(runs, ob["initial"][1]))
    l1, l2 = np.full(runs, pl["initial"][0]), np.full(runs, pl["initial"][1])
    acc = MetricAccumulator(l1, dt, sim["settling_band"], sim["active_threshold"])
    rec = np.empty((n_steps // every + 1, len(COLUMNS)))
    tick = max(1, n_steps // 20)
    with np.errstate(over="ignore", invalid="ignore"):   # diverged paths become NaN, counted later
        for i in range(n_steps + 1):
            t = i * dt
            u = law(t, l1, obs)
            if i % every == 0:
                rec[i // every] = (t, l1[0], l2[0], obs.l1_hat[0], obs.l2_hat[0], u[0],
                                   np.ravel(law.xi)[0], np.ravel(law.P)[0])
            if i == n_steps:
                break
            acc.update(t, l1, u)
            obs.step(l1, u, dt)
            l1, l2 = plant.step(l1, l2, u, noise.next(), dt)
            if progress is not None and i % tick == 0:
                progress(i / n_steps)
    if progress is not None:
        progress(1.0)
    return RunResult(name, acc.finish(l1), dict(zip(COLUMNS, rec.T)), runs)


def reproduce(sc: dict, seed: int, runs: int, controllers=CONTROLLERS, progress=None):
    """All controllers on identical noise; returns (gains, {name: RunResult})."""
    gains = gains_for(sc)
    results = {}
    for name in controllers:
        cb = None if progress is None else (lambda f, name=name: progress(name, f))
        results[name] = simulate(name, sc, seed, runs, gains, cb)
    return gains, results


def n_steps_of(sc: dict) -> int:
    return math.floor(sc["simulation"]["duration"] / sc["simulation"]["dt"] + 0.5)
