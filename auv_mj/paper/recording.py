"""The rerun recording of an `auv-mj paper` run (DIR/recording.rrd): self-contained, headless.

Written in one go with buffered `send_columns`, never per step. `auv-mj replay` recognises it
by meta/versions "kind" = "paper" and re-runs the reproduction from the embedded scenario.

Static entities (text):
    meta/scenario   the resolved paper scenario, TOML, with the seed, runs and noise scale the run
                    used (simulation.seed, simulation.runs, plant.noise_scale)
    meta/versions   JSON: auv_mj, numpy, scipy and rerun versions, seed, runs, "format", "kind"
    meta/run        JSON: run.json of the run, plus "controllers" and "log_every"
    meta/gains      JSON: gains.json of the run
    meta/metrics    JSON: per controller and metric, the value on every path (null: NaN)
Time series on the `sim_time` timeline, path 0 of each controller:
    paper/<controller>/<column>   column in l1, l2, l1_hat, l2_hat, u, xi, P (t is the timeline)
logged every `log_every`-th row of the recorded trajectory, so at most LOG_RATE rows per second.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np

from .metrics import METRIC_KEYS, scalar
from .reproduce import COLUMNS

KIND = "paper"
FORMAT = 1                          # bump when the layout above changes incompatibly
TIMELINE = "sim_time"
LOG_RATE = 200.0                    # Hz, the most rows per second the series are logged at
SERIES = COLUMNS[1:]                # every trajectory column but t (the timeline)
VIEWS = {"l1 and its estimate": ["l1", "l1_hat"], "l2 and its estimate": ["l2", "l2_hat"],
         "u": ["u"], "probability gain xi, P": ["xi", "P"]}


def entity(controller: str, column: str) -> str:
    return f"paper/{controller}/{column}"


def log_every(sc: dict) -> int:
    """Rows of the recorded trajectory (one per simulation.record_dt) per logged row."""
    return max(1, math.ceil(1.0 / (LOG_RATE * sc["simulation"]["record_dt"]) - 1e-9))


def embedded_scenario(sc: dict, seed: int, runs: int) -> dict:
    """The scenario as run: the seed and runs given on the command line written into it."""
    out = copy.deepcopy(sc)
    out["simulation"]["seed"], out["simulation"]["runs"] = int(seed), int(runs)
    return out


def logged(res, every: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(t, {column: values}) of one controller's trajectory as the recording holds it."""
    tr = res.trajectory
    return tr["t"][::every], {c: tr[c][::every] for c in SERIES}


def versions(seed: int, runs: int) -> dict:
    import rerun as rr
    import scipy

    from .. import __version__
    return {"auv_mj": __version__, "numpy": np.__version__, "scipy": scipy.__version__,
            "rerun": rr.__version__, "seed": int(seed), "runs": int(runs), "format": FORMAT,
            "kind": KIND}


def path_metrics(results: dict) -> dict:
    return {name: {k: [scalar(v) for v in res.metrics[k]] for k in METRIC_KEYS}
            for name, res in results.items()}


def blueprint(controllers, compare: bool = False):
    import rerun.blueprint as rrb

    def contents(ctrl, cols):
        out = [f"+ /{entity(ctrl, c)}" for c in cols]
        if compare:                             # replay: the recorded run beside the replayed one
            out += [f"+ /recorded/{entity(ctrl, c)}" for c in cols]
        return out
    return rrb.Blueprint(rrb.Tabs(*(
        rrb.Vertical(*(rrb.TimeSeriesView(name=f"{ctrl}: {name}", contents=contents(ctrl, cols))
                       for name, cols in VIEWS.items()), name=ctrl)
        for ctrl in controllers)), collapse_panels=True)


def write(path: str | Path, sc: dict, seed: int, runs: int, gains, results: dict, info: dict,
          recorded: dict | None = None) -> None:
    """Write the run (`results`: controller -> reproduce.RunResult) to `path`. `recorded` maps
    entity -> (t, values) of a recorded run, logged as recorded/<entity> (replay --out)."""
    import rerun as rr
    import tomli_w

    every = log_every(sc)
    rec = rr.RecordingStream("auv_mj", recording_id=f"paper-{seed}")
    rec.save(str(path), default_blueprint=blueprint(list(results), compare=bool(recorded)))
    static = {
        "meta/scenario": tomli_w.dumps(embedded_scenario(sc, seed, runs)),
        "meta/versions": json.dumps(versions(seed, runs)),
        "meta/run": json.dumps(info | {"controllers": list(results), "log_every": every}),
        "meta/gains": json.dumps(gains.to_json()),
        "meta/metrics": json.dumps(path_metrics(results)),
    }
    for name, text in static.items():
        rec.log(name, rr.TextDocument(text), static=True)
    series = {}
    for name, res in results.items():
        t, cols = logged(res, every)
        series |= {entity(name, c): (t, v) for c, v in cols.items()}
    series |= {f"recorded/{e}": tv for e, tv in (recorded or {}).items()}
    for name, (t, values) in series.items():
        rec.send_columns(name, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                         columns=rr.Scalars.columns(scalars=values))
    rec.flush()
