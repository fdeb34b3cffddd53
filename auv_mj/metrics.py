"""Scalar results of a vehicle run (metrics.json). Units in the names; see README.md."""

from __future__ import annotations

import math

import numpy as np

from .reference import Path


def settling_time(t: np.ndarray, err: np.ndarray, band: float) -> float | None:
    """First time after which err stays inside band; None if it is outside at the end."""
    outside = np.nonzero(err > band)[0]
    if len(outside) == 0:
        return float(t[0])
    last = outside[-1]
    return None if last == len(t) - 1 else float(t[last + 1])


def settled_by_half_time(m: dict) -> bool:
    """Whether a run's metrics (metrics.json) say it settled by half the run."""
    ts = m.get("settling_time_s")
    return bool(m.get("settled")) and ts is not None and ts <= m["sim_time_s"] / 2


def station_error(m: dict) -> float | None:
    """A station-keeping run's error (m), as the result tables report it: the rms after settling
    for a run settled by half-time, otherwise the rms over the second half. Never a window shorter
    than half the run: "after settling" alone is the rms after the last excursion past the band,
    which for a run settling at 299 s of 300 is one second's. From the other fields of a
    metrics.json, so older ones give it too."""
    if m.get("rms_position_error_second_half_m") is None:
        return None
    if settled_by_half_time(m):
        return m["rms_position_error_m"]
    return m["rms_position_error_second_half_m"]


def cross_track(pos: np.ndarray, points) -> np.ndarray:
    """Distance (m) of each position (N, 3) from the reference polyline `points` (K >= 2, 3)."""
    pts = np.asarray(points, float)
    best = np.full(len(pos), np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        L2 = float(ab @ ab)
        s = np.clip(((pos - a) @ ab) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(pos))
        best = np.minimum(best, np.linalg.norm(pos - (a + s[:, None] * ab), axis=1))
    return best


def run_metrics(log, sc, *, thrust_impulse, thrust_energy, on_time, saturation_fraction,
                wall_time, sim_time, stepped_time=None, complete=True, stats=None) -> dict:
    """`sim_time`: the last logged time; `stepped_time`: the time actually stepped (the duty
    cycle's denominator, >= sim_time). A run that did not complete (diverged, interrupted,
    failed) is never "settled": nothing says it would have stayed in the band. `stats`: an
    ErrorStats that saw every row, for a run whose `log` keeps only every n-th row."""
    from .logschema import COL
    if stats is not None:
        duration = max(sim_time if stepped_time is None else stepped_time, 1e-12)
        # (a run this long keeps every n-th row: the cross-track error is not accumulated)
        out = {"rms_cross_track_error_m": None, "max_cross_track_error_m": None,
               **stats.as_dict(complete), "rms_station_error_m": None,
               "thrust_impulse_Ns": float(thrust_impulse), "thrust_energy": float(thrust_energy),
               "thruster_on_time_s": float(on_time), "duty_cycle": min(1.0, float(on_time / duration)),
               "mean_P": stats.mean_P, "saturation_fraction": float(saturation_fraction),
               "peak_thrust_N": stats.peak_thrust, "sim_time_s": float(sim_time),
               "wall_time_s": float(wall_time),
               "realtime_factor": float(sim_time / wall_time) if wall_time > 0 else None}
        out["rms_station_error_m"] = station_error(out)
        return out
    t = log[:, COL["t"]]
    pos = log[:, [COL["x"], COL["y"], COL["z"]]]
    ref = log[:, [COL["x_ref"], COL["y_ref"], COL["z_ref"]]]
    err = np.linalg.norm(pos - ref, axis=1)
    band = sc["output"]["settle_band"]
    ts = settling_time(t, err, band) if len(t) and complete else None
    after = t >= ts if ts is not None else np.ones_like(t, dtype=bool)
    e = err[after]
    thrust = log[:, COL["thrust"]]
    duration = max(sim_time if stepped_time is None else stepped_time, 1e-12)
    points = sc["reference"]["points"]
    xte = None
    if len(points) > 1 and sc["reference"]["speed"] > 0 and len(t):
        # path following: while the reference moves along the polyline (after it stops, the
        # error is a station keeping one: rms_position_error_m)
        moving = t <= Path(points, sc["reference"]["speed"]).duration
        xte = cross_track(pos[moving], points) if moving.any() else None
    out = {
        # distance from the reference's polyline while it moves (None for a set-point)
        "rms_cross_track_error_m": float(math.sqrt(np.mean(xte ** 2))) if xte is not None else None,
        "max_cross_track_error_m": float(xte.max()) if xte is not None else None,
        "settled": ts is not None,
        "settling_time_s": ts,
        "rms_position_error_m": float(math.sqrt(np.mean(e ** 2))) if len(e) else None,
        "max_position_error_m": float(e.max()) if len(e) else None,
        "final_position_error_m": float(err[-1]) if len(err) else None,
        # the band-based settling time can come late; the second half is the plain complement
        "rms_position_error_second_half_m": (float(math.sqrt(np.mean(err[t >= t[-1] / 2] ** 2)))
                                             if len(t) else None),
        # (filled in below from the fields above: station_error)
        "rms_station_error_m": None,
        "thrust_impulse_Ns": float(thrust_impulse),
        "thrust_energy": float(thrust_energy),
        "thruster_on_time_s": float(on_time),
        "duty_cycle": min(1.0, float(on_time / duration)),
        "mean_P": float(np.nanmean(log[:, COL["P"]])) if len(t) else None,
        "saturation_fraction": float(saturation_fraction),
        "peak_thrust_N": float(np.abs(thrust).max()) if len(t) else 0.0,
        "sim_time_s": float(sim_time),
        "wall_time_s": float(wall_time),
        "realtime_factor": float(sim_time / wall_time) if wall_time > 0 else None,
    }
    out["rms_station_error_m"] = station_error(out)
    return out


class ErrorStats:
    """The log-derived metrics of run_metrics accumulated block by block over every logged row,
    in bounded memory, for runs too long to keep their log whole (runner.MAX_ROWS). Exact but
    for the order of summation, except the second-half rms: its window starts at the first row
    of the `every`-row grid at or after half the run (at most every - 1 rows late)."""

    def __init__(self, band: float, every: int):
        self.band, self.every = band, every
        self.n, self.s_all, self.max_all = 0, 0.0, -math.inf
        self.n_in, self.s_in, self.max_in = 0, 0.0, -math.inf   # since the last row outside the band
        self.t_in = None              # time of the first of those rows
        self.t_last = self.final = None
        self.grid_t: list[float] = []  # at rows k = 0, every, 2 every, ...: t_k and the sum of
        self.grid_s: list[float] = []  # err^2 over the rows before k
        self._p_sum, self._p_n, self._peak = 0.0, 0, None

    def add(self, block: np.ndarray) -> None:
        from .logschema import COL
        if not len(block):
            return
        t = block[:, COL["t"]]
        err = np.linalg.norm(block[:, [COL["x"], COL["y"], COL["z"]]]
                             - block[:, [COL["x_ref"], COL["y_ref"], COL["z_ref"]]], axis=1)
        e2 = err ** 2
        cs = np.concatenate([[0.0], np.cumsum(e2)])
        on_grid = np.nonzero((self.n + np.arange(len(t))) % self.every == 0)[0]
        self.grid_t.extend(t[on_grid].tolist())
        self.grid_s.extend((self.s_all + cs[on_grid]).tolist())
        outside = np.nonzero(err > self.band)[0]
        if len(outside):
            tail = slice(outside[-1] + 1, None)
            self.n_in, self.s_in = len(err[tail]), float(np.sum(e2[tail]))
            self.max_in = float(err[tail].max()) if self.n_in else -math.inf
            self.t_in = float(t[tail][0]) if self.n_in else None
        else:
            if self.t_in is None:
                self.t_in = float(t[0])
            self.n_in += len(err)
            self.s_in += float(np.sum(e2))
            self.max_in = max(self.max_in, float(err.max()))
        self.n += len(err)
        self.s_all += float(cs[-1])
        self.max_all = max(self.max_all, float(err.max()))
        self.t_last, self.final = float(t[-1]), float(err[-1])
        P = block[:, COL["P"]]
        ok = ~np.isnan(P)
        self._p_sum += float(np.sum(P[ok]))
        self._p_n += int(ok.sum())
        peak = float(np.abs(block[:, COL["thrust"]]).max())
        self._peak = peak if self._peak is None or math.isnan(peak) else max(self._peak, peak)

    @property
    def mean_P(self) -> float | None:
        if not self.n:
            return None
        return self._p_sum / self._p_n if self._p_n else float("nan")

    @property
    def peak_thrust(self) -> float:
        return 0.0 if self._peak is None else self._peak

    def as_dict(self, complete: bool = True) -> dict:
        if not self.n:
            return {"settled": False, "settling_time_s": None, "rms_position_error_m": None,
                    "max_position_error_m": None, "final_position_error_m": None,
                    "rms_position_error_second_half_m": None}
        settled = complete and self.n_in > 0
        n, s, mx = (self.n_in, self.s_in, self.max_in) if settled else (self.n, self.s_all, self.max_all)
        j = min(int(np.searchsorted(self.grid_t, self.t_last / 2, side="left")), len(self.grid_t) - 1)
        n_half = self.n - j * self.every
        return {"settled": settled, "settling_time_s": self.t_in if settled else None,
                "rms_position_error_m": math.sqrt(s / n), "max_position_error_m": mx,
                "final_position_error_m": self.final,
                "rms_position_error_second_half_m": math.sqrt(max(self.s_all - self.grid_s[j], 0.0) / n_half)}
