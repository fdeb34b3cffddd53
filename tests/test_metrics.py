"""metrics.json's station-keeping error: never a window shorter than half the run."""

import math

import numpy as np
import pytest

from auv_mj.logschema import COL
from auv_mj.metrics import run_metrics, station_error

T, DT = 300.0, 0.05


def _log(err: np.ndarray) -> np.ndarray:
    """A logged run whose position error is `err` (along north), the reference at the origin."""
    t = np.arange(len(err)) * DT
    log = np.zeros((len(t), len(COL)))
    log[:, COL["t"]] = t
    log[:, COL["x"]] = err
    return log


def _metrics(err: np.ndarray) -> dict:
    sc = {"output": {"settle_band": 0.5}, "reference": {"points": [[0.0, 0.0, 0.0]], "speed": 0.0}}
    return run_metrics(_log(err), sc, thrust_impulse=0.0, thrust_energy=0.0, on_time=0.0,
                       saturation_fraction=0.0, wall_time=1.0, sim_time=T)


def _rms(x: np.ndarray) -> float:
    return math.sqrt(float(np.mean(x ** 2)))


def _trace(t_last_excursion: float) -> np.ndarray:
    """0.2 m everywhere but one excursion to 0.6 m at t_last_excursion, then 0.45 m (inside the
    0.5 m band) for ten seconds."""
    t = np.arange(int(round(T / DT)) + 1) * DT
    err = np.full(len(t), 0.2)
    err[(t > t_last_excursion) & (t <= t_last_excursion + 10.0)] = 0.45
    err[np.argmin(abs(t - t_last_excursion))] = 0.6
    return err


def test_a_run_settling_by_half_time_is_judged_after_settling():
    err = _trace(100.0)
    m = _metrics(err)
    t = np.arange(len(err)) * DT
    assert m["settled"] and m["settling_time_s"] == pytest.approx(100.0 + DT)
    assert m["rms_station_error_m"] == pytest.approx(_rms(err[t > 100.0 + DT / 2]), rel=1e-12)
    assert m["rms_station_error_m"] == m["rms_position_error_m"]


def test_a_run_settling_in_its_last_seconds_is_judged_over_its_second_half():
    # settled at 289 s: "after settling" is the 0.45 m of its last 11 s, the second half 0.2 m
    err = _trace(289.0)
    m = _metrics(err)
    t = np.arange(len(err)) * DT
    assert m["settled"] and m["rms_position_error_m"] > 0.4
    assert m["rms_station_error_m"] == pytest.approx(_rms(err[t >= T / 2]), rel=1e-12)
    assert m["rms_station_error_m"] < 0.25


def test_a_run_that_never_settles_is_judged_over_its_second_half():
    err = _trace(150.0)
    err[-1] = 0.7                                           # outside the band at the end
    m = _metrics(err)
    t = np.arange(len(err)) * DT
    assert not m["settled"]
    assert m["rms_station_error_m"] == pytest.approx(_rms(err[t >= T / 2]), rel=1e-12)


def test_station_error_reads_older_metrics_files():
    old = {"settled": True, "settling_time_s": 299.6, "rms_position_error_m": 0.49,
           "rms_position_error_second_half_m": 0.25, "sim_time_s": 300.0}
    assert station_error(old) == 0.25
    assert station_error({**old, "settling_time_s": 150.0}) == 0.49
    assert station_error({**old, "settled": False, "settling_time_s": None}) == 0.25
    assert station_error({**old, "rms_position_error_second_half_m": None}) is None


def test_settling_odds_counts_completed_set_point_runs_per_band(tmp_path):
    import json
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    import settling_odds
    base = {"rms_cross_track_error_m": None, "diverged": None}
    runs = {1: (0.10, True, 30.0), 2: (0.12, True, 150.0), 3: (0.35, False, None),
            4: (0.10, True, 10.0)}
    for k, (e, settled, ts) in runs.items():
        d = tmp_path / "row" / "station_keeping" / f"seed_{k}"
        d.mkdir(parents=True)
        m = {**base, "rms_position_error_second_half_m": e, "settled": settled, "settling_time_s": ts}
        if k == 4:
            m["diverged"] = "speed above 3 m/s"              # not counted
        (d / "metrics.json").write_text(json.dumps(m))
    path = tmp_path / "row" / "waypoints" / "seed_1"           # a path: not counted
    path.mkdir(parents=True)
    (path / "metrics.json").write_text(json.dumps({**base, "rms_cross_track_error_m": 0.2,
                                                   "rms_position_error_second_half_m": 0.1,
                                                   "settled": True, "settling_time_s": 5.0}))
    rs = settling_odds.runs([tmp_path])
    assert sorted(rs) == [(0.10, True), (0.12, False), (0.35, False)]
    lines = settling_odds.table(rs)
    assert "| 0.00-0.15 | 2 | 0.50 |" in lines and "| 0.30-0.40 | 1 | 0.00 |" in lines


def test_the_run_message_gives_a_late_settlers_second_half():
    from auv_mj.commands.run import _error
    sc = {"output": {"settle_band": 0.5}, "reference": {"points": [[0.0, 0.0, 0.0]], "speed": 0.0}}
    late, early = _error(_metrics(_trace(289.0)), sc), _error(_metrics(_trace(100.0)), sc)
    assert "settled after half-time" in late and "over its second half" in late
    assert "half-time" not in early and "after settling at 100" in early
