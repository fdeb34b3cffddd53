"""Replay a recording: re-simulate its embedded scenario and compare every logged variable.

A recording is self-contained (recording.py): the resolved scenario with its seed, the model,
the parameters and the versions travel inside it. `replay(path)` reads it back with rerun's
own reader, runs the scenario again with this code, and reports, per logged variable, the
largest absolute deviation and when it happened. On the same machine with the same versions
the replay is bit-identical (deviation 0); `tol` (absolute, in each variable's own unit)
decides what counts as a divergence.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__, rrd, runner, scenario
from .errors import BadInput
from .paths import MODEL_XML
from .recording import FORMAT

DEFAULT_TOL = 1e-9


@dataclass
class Deviation:
    variable: str
    t: float            # time of the largest deviation (s)
    recorded: float
    replayed: float
    abs_dev: float      # inf where one is NaN and the other is not
    first_t: float | None = None   # first time the deviation exceeded the tolerance


@dataclass
class ReplayReport:
    path: Path
    tol: float
    deviations: list[Deviation]                 # every variable, largest first
    notes: list[str] = field(default_factory=list)
    result: runner.RunResult | None = None
    recorded: dict = field(default_factory=dict)   # column -> (t, values) as recorded

    @property
    def ok(self) -> bool:
        return all(d.abs_dev <= self.tol for d in self.deviations)

    @property
    def first_divergence(self) -> Deviation | None:
        bad = [d for d in self.deviations if d.first_t is not None]
        return min(bad, key=lambda d: (d.first_t, -d.abs_dev)) if bad else None

    @property
    def max_abs_dev(self) -> float:
        return max((d.abs_dev for d in self.deviations), default=0.0)


def load(path: str | Path) -> tuple[rrd.Recording, dict]:
    """The recording and its embedded (raw) scenario; BadInput says what is wrong with it."""
    path = Path(path)
    rec = rrd.read(path)
    if "meta/versions" not in rec.static:
        raise BadInput(f"{path}: a rerun recording, but not one written by auv_mj (no meta/versions)")
    versions = rec.versions
    if versions.get("format") != FORMAT or versions.get("kind", "vehicle") != "vehicle":
        raise BadInput(f"{path}: recording format {versions.get('format')!r} ({versions.get('kind', 'vehicle')}) "
                       f"from auv_mj {versions.get('auv_mj', '?')}; this auv_mj {__version__} replays "
                       f"vehicle recordings of format {FORMAT}")
    if "meta/scenario" not in rec.static:
        raise BadInput(f"{path}: the recording has no embedded scenario (meta/scenario)")
    try:
        raw = tomllib.loads(rec.static["meta/scenario"])
    except tomllib.TOMLDecodeError as exc:
        raise BadInput(f"{path}: the embedded scenario is not valid TOML ({exc})") from None
    return rec, raw


def replay(path: str | Path, overrides: list[str] = (), tol: float = DEFAULT_TOL,
           progress=None) -> ReplayReport:
    path = Path(path)
    rec, raw = load(path)
    sc = scenario.resolve(raw, f"{path} (embedded scenario)", list(overrides))
    result = runner.run(sc, progress=progress)
    notes = _notes(rec, result, overrides)
    recorded, deviations = {}, []
    for col in runner.COLUMNS[1:]:
        key = f"state/{col}"
        if key not in rec.series:
            notes.append(f"{col}: not in the recording, not compared")
            continue
        t_rec, v_rec = rec.series[key]
        recorded[col] = (t_rec, v_rec)
        deviations.append(_compare(col, t_rec, v_rec, result.column("t"), result.column(col), tol))
    n_rec = len(rec.series.get("state/x", ((),))[0])
    if n_rec != len(result.log):
        notes.append(f"the recording has {n_rec} logged rows, the replay {len(result.log)}"
                     + (f" (replay: {result.diverged})" if result.diverged else ""))
    deviations.sort(key=lambda d: -d.abs_dev)
    return ReplayReport(path, tol, deviations, notes, result, recorded)


def _compare(col, t_rec, v_rec, t_rep, v_rep, tol) -> Deviation:
    n = min(len(t_rec), len(t_rep))
    if n == 0:
        return Deviation(col, math.nan, math.nan, math.nan, math.inf, 0.0)
    a, b, t = v_rec[:n], v_rep[:n], t_rep[:n]
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    dev = np.where(nan_a & nan_b, 0.0, np.where(nan_a | nan_b, np.inf, np.abs(a - b)))
    if len(t_rec) != len(t_rep):       # a run that ends earlier differs from there on
        dev = np.append(dev, np.inf)
        t = np.append(t, t_rec[n] if len(t_rec) > n else t_rep[n])
        a, b = np.append(a, v_rec[n] if len(v_rec) > n else np.nan), np.append(b, v_rep[n] if len(v_rep) > n else np.nan)
    i = int(np.argmax(dev))
    over = np.nonzero(dev > tol)[0]
    return Deviation(col, float(t[i]), float(a[i]), float(b[i]), float(dev[i]),
                     float(t[over[0]]) if len(over) else None)


def _notes(rec: rrd.Recording, result, overrides) -> list[str]:
    import mujoco
    notes = []
    v = rec.versions
    for name, now in (("auv_mj", __version__), ("mujoco", mujoco.__version__), ("numpy", np.__version__)):
        if v.get(name) != now:
            notes.append(f"recorded with {name} {v.get(name)}, replayed with {now}: bit-identity is not expected")
    if rec.static.get("meta/model") not in (None, Path(MODEL_XML).read_text()):
        notes.append("models/torpedo.xml differs from the model embedded in the recording")
    if overrides:
        notes.append("what-if replay with " + ", ".join(overrides))
    else:
        try:
            recorded_params = tomllib.loads(rec.static.get("meta/params", ""))
        except tomllib.TOMLDecodeError:
            recorded_params = {}
        changed = sorted(k for k, val in result.params.items() if recorded_params.get(k, val) != val)
        if changed:
            notes.append("parameters differ from the recording's: " + ", ".join(changed))
    return notes


def format_table(report: ReplayReport, rows: int = 10) -> str:
    lines = [f"{'variable':<16} {'time (s)':>9} {'recorded':>14} {'replayed':>14} {'|deviation|':>12}"]
    for d in report.deviations[:rows]:
        lines.append(f"{d.variable:<16} {d.t:9.3f} {d.recorded:14.8g} {d.replayed:14.8g} {d.abs_dev:12.3e}")
    return "\n".join(lines)
