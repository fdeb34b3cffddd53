"""Replay a recording: re-simulate its embedded scenario and compare every logged variable.

A recording is self-contained (recording.py): the resolved scenario with its seed, the model,
the parameters and the versions travel inside it. `replay(path)` reads it back with rerun's
own reader, runs the scenario again with this code, and reports, per logged variable, the
largest absolute deviation and when it happened. On the same machine with the same versions
the replay is bit-identical (deviation 0); `tol` (absolute, in each variable's own unit)
decides what counts as a divergence.

Two kinds of recording (meta/versions "kind"): "vehicle" (recording.py, `auv-mj run`) re-runs
the vehicle scenario and compares every state/<column>; "paper" (paper/recording.py, `auv-mj
paper`) re-runs the eq. (41) reproduction with the embedded scenario and seed and compares every
paper/<controller>/<column> series and, per path, the metrics in meta/metrics.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__, rrd, runner, scenario
from .errors import BadInput
from .paths import model_xml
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
class PaperRun:
    """A replayed `auv-mj paper` run: what paper.outputs.write_outputs needs."""
    sc: dict
    seed: int
    runs: int
    gains: object                   # control.synthesis.Gains
    results: dict                   # controller -> paper.reproduce.RunResult


@dataclass
class ReplayReport:
    path: Path
    tol: float
    deviations: list[Deviation]                 # every variable, largest first
    notes: list[str] = field(default_factory=list)
    result: runner.RunResult | None = None
    recorded: dict = field(default_factory=dict)   # column (paper: entity) -> (t, values) as recorded
    kind: str = "vehicle"
    paper: PaperRun | None = None                  # the replayed run of a paper recording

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


def formats() -> dict[str, int]:
    """Recording kind -> the format this auv_mj replays."""
    from .paper import recording as paper_recording
    return {"vehicle": FORMAT, paper_recording.KIND: paper_recording.FORMAT}


def load_any(path: str | Path) -> tuple[rrd.Recording, dict, str]:
    """The recording, its embedded (raw) scenario and its kind ("vehicle" or "paper");
    BadInput says what is wrong with it."""
    path = Path(path)
    rec = rrd.read(path)
    if "meta/versions" not in rec.static:
        raise BadInput(f"{path}: a rerun recording, but not one written by auv_mj (no meta/versions)")
    try:
        versions = rec.versions
    except ValueError:
        raise BadInput(f"{path}: meta/versions is not valid JSON") from None
    kind, known = versions.get("kind", "vehicle"), formats()
    if versions.get("format") != known.get(kind):
        raise BadInput(f"{path}: recording format {versions.get('format')!r} ({kind}) "
                       f"from auv_mj {versions.get('auv_mj', '?')}; this auv_mj {__version__} replays "
                       + " and ".join(f"{k} recordings of format {f}" for k, f in known.items()))
    if "meta/scenario" not in rec.static:
        raise BadInput(f"{path}: the recording has no embedded scenario (meta/scenario)")
    try:
        raw = tomllib.loads(rec.static["meta/scenario"])
    except tomllib.TOMLDecodeError as exc:
        raise BadInput(f"{path}: the embedded scenario is not valid TOML ({exc})") from None
    return rec, raw, kind


def load(path: str | Path) -> tuple[rrd.Recording, dict]:
    """A vehicle recording and its embedded (raw) scenario."""
    rec, raw, kind = load_any(path)
    if kind != "vehicle":
        raise BadInput(f"{path}: a {kind} recording, not a vehicle one")
    return rec, raw


def replay(path: str | Path, overrides: list[str] = (), tol: float = DEFAULT_TOL,
           progress=None, loaded: tuple | None = None) -> ReplayReport:
    """Replay the recording at `path` (`loaded`: what load_any(path) returned, if already read);
    `progress(fraction)` is called while re-simulating."""
    path = Path(path)
    rec, raw, kind = loaded or load_any(path)
    if kind == "paper":
        return _replay_paper(path, rec, raw, overrides, tol, progress)
    sc = scenario.resolve(raw, f"{path} (embedded scenario)", list(overrides))
    result = runner.run(sc, progress=progress)
    if result.interrupted:
        raise KeyboardInterrupt
    if result.failed:
        from .errors import RunFailed
        raise RunFailed(f"the replayed run failed: {result.failed}")
    notes = _notes(rec, result, overrides)
    recorded, deviations = {}, []
    for col in runner.COLUMNS[1:]:
        key = f"state/{col}"
        if key not in rec.series:
            if not np.isnan(result.column(col)).all():   # (a column this run leaves empty: silent)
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


def _abs_dev(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b|, 0 where both are NaN, inf where only one is."""
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    return np.where(nan_a & nan_b, 0.0, np.where(nan_a | nan_b, np.inf, np.abs(a - b)))


def _compare(col, t_rec, v_rec, t_rep, v_rep, tol) -> Deviation:
    n = min(len(t_rec), len(t_rep))
    if n == 0:
        return Deviation(col, math.nan, math.nan, math.nan, math.inf, 0.0)
    a, b, t = v_rec[:n], v_rep[:n], t_rep[:n]
    dev = _abs_dev(a, b)
    if len(t_rec) != len(t_rep):       # a run that ends earlier differs from there on
        dev = np.append(dev, np.inf)
        t = np.append(t, t_rec[n] if len(t_rec) > n else t_rep[n])
        a, b = np.append(a, v_rec[n] if len(v_rec) > n else np.nan), np.append(b, v_rep[n] if len(v_rep) > n else np.nan)
    i = int(np.argmax(dev))
    over = np.nonzero(dev > tol)[0]
    return Deviation(col, float(t[i]), float(a[i]), float(b[i]), float(dev[i]),
                     float(t[over[0]]) if len(over) else None)


def _version_notes(recorded: dict, now: dict) -> list[str]:
    return [f"recorded with {name} {recorded.get(name)}, replayed with {version}: bit-identity is not expected"
            for name, version in now.items() if recorded.get(name) != version]


def _notes(rec: rrd.Recording, result, overrides) -> list[str]:
    import mujoco
    notes = _version_notes(rec.versions, {"auv_mj": __version__, "mujoco": mujoco.__version__,
                                          "numpy": np.__version__})
    xml = model_xml(result.scenario.get("vehicle", {}).get("damping", "estimated"))
    if rec.static.get("meta/model") not in (None, xml.read_text()):
        notes.append(f"models/remus100/{xml.name} differs from the model embedded in the recording")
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


def _replay_paper(path: Path, rec: rrd.Recording, raw: dict, overrides, tol: float,
                  progress) -> ReplayReport:
    """Re-run the paper reproduction of a "paper" recording and compare every logged series
    (variable <controller>/<column>) and the per-path metrics (<controller>/<metric>)."""
    from .paper import recording as paper_recording
    from .paper.reproduce import CONTROLLERS, reproduce
    from .paper.scenario import resolve

    sc = resolve(raw, f"{path} (embedded scenario)", overrides)
    seed, runs = sc["simulation"]["seed"], sc["simulation"]["runs"]
    cb = None if progress is None else (
        lambda name, f: progress((CONTROLLERS.index(name) + f) / len(CONTROLLERS)))
    gains, results = reproduce(sc, seed, runs, progress=cb)
    notes = _paper_notes(rec, gains, overrides)
    every = paper_recording.log_every(sc)
    recorded, deviations = {}, []
    for ctrl in CONTROLLERS:
        t_rep, cols = paper_recording.logged(results[ctrl], every)
        for col in paper_recording.SERIES:
            key = paper_recording.entity(ctrl, col)
            if key not in rec.series:
                notes.append(f"{ctrl}/{col}: not in the recording, not compared")
                continue
            t_rec, v_rec = recorded[key] = rec.series[key]
            deviations.append(_compare(f"{ctrl}/{col}", t_rec, v_rec, t_rep, cols[col], tol))
    t_rec = rec.series.get(paper_recording.entity(CONTROLLERS[0], "l1"), ((),))[0]
    t_rep = paper_recording.logged(results[CONTROLLERS[0]], every)[0]
    if len(t_rec) != len(t_rep):
        notes.append(f"the recording has {len(t_rec)} logged rows per controller, the replay {len(t_rep)}")
    elif len(t_rec) and np.max(np.abs(t_rec - t_rep)) > 1e-6:
        notes.append("the logged times differ from the replay's (a changed simulation.record_dt?)")
    deviations += _compare_paper_metrics(rec, results, sc["simulation"]["duration"], tol, notes)
    deviations.sort(key=lambda d: -d.abs_dev)
    return ReplayReport(path, tol, deviations, notes, None, recorded, kind="paper",
                        paper=PaperRun(sc, seed, runs, gains, results))


def _compare_paper_metrics(rec: rrd.Recording, results: dict, end: float, tol: float,
                           notes: list[str]) -> list[Deviation]:
    """Per controller and metric, the largest deviation over paths; reported at the end time
    (metrics exist only once the run is over), the path in brackets when there are several."""
    from .paper.metrics import METRIC_KEYS
    try:
        recorded = json.loads(rec.static["meta/metrics"])
    except (KeyError, ValueError):
        notes.append("no per-path metrics (meta/metrics) in the recording: metrics not compared")
        return []
    out = []
    for ctrl, res in results.items():
        for key in METRIC_KEYS:
            if key not in recorded.get(ctrl, {}):
                continue
            a = np.array([math.nan if v is None else v for v in recorded[ctrl][key]], float)
            b = np.asarray(res.metrics[key], float)
            if len(a) != len(b) or len(a) == 0:      # other paths: not comparable
                out.append(Deviation(f"{ctrl}/{key}", end, math.nan, math.nan, math.inf, end))
                continue
            dev = _abs_dev(a, b)
            i = int(np.argmax(dev))
            name = f"{ctrl}/{key}" + (f"[{i}]" if len(a) > 1 else "")
            out.append(Deviation(name, end, float(a[i]), float(b[i]), float(dev[i]),
                                 end if dev[i] > tol else None))
    if any(len(recorded.get(c, {}).get("iae", ())) != r.runs for c, r in results.items()):
        notes.append("the recording and the replay have different numbers of paths (simulation.runs)")
    return out


def _paper_notes(rec: rrd.Recording, gains, overrides) -> list[str]:
    import scipy
    notes = _version_notes(rec.versions, {"auv_mj": __version__, "numpy": np.__version__,
                                          "scipy": scipy.__version__})
    if overrides:
        notes.append("what-if replay with " + ", ".join(overrides))
        return notes
    try:
        recorded = json.loads(rec.static.get("meta/gains", "{}"))
    except ValueError:
        recorded = {}
    changed = sorted(k for k, v in gains.to_json().items() if recorded.get(k, v) != v)
    if changed:
        notes.append("synthesised gains differ from the recording's: " + ", ".join(
            f"{k} {recorded[k]:.10g} -> {gains.to_json()[k]:.10g}" if isinstance(recorded[k], float) else k
            for k in changed))
    return notes


def format_table(report: ReplayReport, rows: int = 10) -> str:
    w = max([16] + [len(d.variable) for d in report.deviations[:rows]])
    lines = [f"{'variable':<{w}} {'time (s)':>9} {'recorded':>14} {'replayed':>14} {'|deviation|':>12}"]
    for d in report.deviations[:rows]:
        lines.append(f"{d.variable:<{w}} {d.t:9.3f} {d.recorded:14.8g} {d.replayed:14.8g} {d.abs_dev:12.3e}")
    return "\n".join(lines)
