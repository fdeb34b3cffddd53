"""Closed-loop metrics of the paper reproduction, accumulated online (vectorised over paths).

Per path: settling_time_s (first time after which |l1| stays within `band` * |l1(0)|, the 2 %
band; NaN if the last sample is outside), peak_abs_u, control_energy (integral of u^2),
actuator_on_time_s (time with u != 0), duty_cycle (on time / duration), active_time_s (time with
|u| > `active_threshold`, a reading of the paper's "action time" for controllers that are never
exactly off), iae (integral of |l1|), final_abs_l1. Integrals use the rectangle rule on the
simulation grid, exact for the sampled-and-held u. A path that leaves the finite range
(Euler-Maruyama blow-up of the quadratic noise) gets NaN metrics and is counted as diverged.
"""

from __future__ import annotations

import numpy as np
from scipy import stats

METRIC_KEYS = ("settling_time_s", "peak_abs_u", "control_energy", "actuator_on_time_s",
               "duty_cycle", "active_time_s", "iae", "final_abs_l1")


class MetricAccumulator:
    def __init__(self, l1_initial, dt: float, band: float = 0.02, active_threshold: float = 0.1):
        l1_initial = np.asarray(l1_initial, float)
        self.dt = float(dt)
        self.limit = band * np.abs(l1_initial)
        self.active_threshold = active_threshold
        z = np.zeros_like(l1_initial)
        self.last_outside = np.full_like(z, np.nan)   # last sample time with |l1| outside the band
        self.peak = z.copy()
        # running sums over steps; multiplied by dt once at the end (fewer operations per step)
        self.sum_u2 = z.copy()
        self.n_on = z.copy()
        self.n_active = z.copy()
        self.sum_abs_l1 = z.copy()
        self.duration = 0.0

    def update(self, t: float, l1, u) -> None:
        """Account for the interval [t, t + dt] with u held and l1 its value at t."""
        abs_l1, abs_u = np.abs(l1), np.abs(u)
        self.last_outside[abs_l1 > self.limit] = t
        np.maximum(self.peak, abs_u, out=self.peak)
        self.sum_u2 += u * u
        self.n_on += u != 0
        self.n_active += abs_u > self.active_threshold
        self.sum_abs_l1 += abs_l1
        self.duration = t + self.dt

    def finish(self, l1_final) -> dict[str, np.ndarray]:
        """Per-path metrics; `l1_final` is l1 at the end time."""
        T = self.duration
        abs_final = np.abs(l1_final)
        outside_now = abs_final > self.limit
        settling = np.where(outside_now, np.nan,
                            np.where(np.isnan(self.last_outside), 0.0, self.last_outside + self.dt))
        dt = self.dt
        energy, iae = self.sum_u2 * dt, self.sum_abs_l1 * dt
        finite = np.isfinite(abs_final) & np.isfinite(energy) & np.isfinite(iae)
        out = {
            "settling_time_s": settling,
            "peak_abs_u": self.peak.copy(),
            "control_energy": energy,
            "actuator_on_time_s": self.n_on * dt,
            "duty_cycle": self.n_on * dt / T,
            "active_time_s": self.n_active * dt,
            "iae": iae,
            "final_abs_l1": abs_final,
        }
        return {k: np.where(finite, v, np.nan) for k, v in out.items()}


def summarise(values: np.ndarray) -> dict:
    """Mean, std, median and 95 % intervals over paths; NaN (unsettled or diverged) paths are excluded
    and counted. `ci95_mean` is the Student-t interval of the mean, `range95` the 2.5-97.5 %
    percentiles of the paths themselves."""
    v = np.asarray(values, float)
    ok = v[np.isfinite(v)]
    n = ok.size
    out = {"n": int(n), "n_excluded": int(v.size - n)}
    if n == 0:
        return out | {"mean": None, "std": None, "median": None, "ci95_mean": None, "range95": None}
    mean = float(ok.mean())
    std = float(ok.std(ddof=1)) if n > 1 else 0.0
    half = float(stats.t.ppf(0.975, n - 1) * std / np.sqrt(n)) if n > 1 else 0.0
    return out | {"mean": mean, "std": std, "median": float(np.median(ok)),
                  "ci95_mean": [mean - half, mean + half],
                  "range95": [float(np.percentile(ok, 2.5)), float(np.percentile(ok, 97.5))]}


def scalar(value) -> float | None:
    """JSON-friendly scalar: NaN becomes None (null)."""
    value = float(value)
    return value if np.isfinite(value) else None
