"""The files of one `auv-mj paper` run: gains.json, metrics.json, run.json, trajectories/*.csv,
figures/*.png, claims.md and recording.rrd (the self-contained, replayable record: recording.py)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..control.synthesis import Gains
from .claims import claims_markdown, load_run
from .figures import write_figures
from .metrics import METRIC_KEYS, scalar, summarise
from .reproduce import COLUMNS, RunResult, reproduce


def metrics_json(results: dict[str, RunResult]) -> dict:
    """Per controller: the metric values (one path) or their summary over paths (runs > 1)."""
    out = {}
    for name, res in results.items():
        if res.runs == 1:
            out[name] = {k: scalar(res.metrics[k][0]) for k in METRIC_KEYS}
        else:
            out[name] = {k: summarise(res.metrics[k]) for k in METRIC_KEYS}
    return out


def run_info(sc: dict, scenario_file, seed: int, runs: int, results: dict[str, RunResult]) -> dict:
    sim = sc["simulation"]
    return {
        "scenario": str(scenario_file), "seed": seed, "runs": runs,
        "noise_scale": sc["plant"]["noise_scale"], "dt": sim["dt"], "duration": sim["duration"],
        "u_max": sim["u_max"], "saturated": sim["u_max"] > 0,
        "active_threshold": sim["active_threshold"], "settling_band": sim["settling_band"],
        "diverged": {n: int(np.sum(~np.isfinite(r.metrics["final_abs_l1"]))) for n, r in results.items()},
        "probability_gain": sc["probability_gain"], "pid": sc["pid"],
    }


def write_json(path: Path, data) -> None:
    path.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")


def write_trajectory(path: Path, res: RunResult) -> None:
    table = np.column_stack([res.trajectory[c] for c in COLUMNS])
    np.savetxt(path, table, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")


def write_run(out: Path, gains: Gains, results: dict[str, RunResult], info: dict) -> None:
    (out / "trajectories").mkdir(parents=True, exist_ok=True)
    write_json(out / "gains.json", gains.to_json())
    write_json(out / "metrics.json", metrics_json(results))
    write_json(out / "run.json", info)
    for name, res in results.items():
        write_trajectory(out / "trajectories" / f"{name}.csv", res)


def write_outputs(out: Path, sc: dict, scenario_label, seed: int, runs: int, gains: Gains,
                  results: dict[str, RunResult], recorded: dict | None = None) -> dict:
    """Every output file of a finished run; returns run.json's content. `recorded` (replay
    --out): series of a recorded run that recording.rrd shows beside this one."""
    from . import recording
    info = run_info(sc, scenario_label, seed, runs, results)
    write_run(out, gains, results, info)
    note = f"saturated |u| <= {sc['simulation']['u_max']:g}" if info["saturated"] else ""
    write_figures(results, out / "figures", note)
    (out / "claims.md").write_text(claims_markdown(load_run(out)))
    recording.write(out / "recording.rrd", sc, seed, runs, gains, results, info, recorded)
    return info


def reproduce_into(out: Path, sc: dict, scenario_label, seed: int, runs: int, progress=None):
    """Run the three controllers and write every output file; returns (gains, results, info)."""
    gains, results = reproduce(sc, seed, runs, progress=progress)
    info = write_outputs(out, sc, scenario_label, seed, runs, gains, results)
    return gains, results, info
