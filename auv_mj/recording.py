"""Headless rerun recordings (.rrd) of a run: self-contained and quick to write.

The whole run is sent as columns (`send_columns`), never per step: logging costs a few
milliseconds per run, not ~100 us per step. World entities use NED (rerun's FRD view
coordinates: x forward/north, y right/east, z down); the hull pose is the body->NED quaternion.

Static entities make a recording self-contained (replay needs nothing else):
    meta/scenario     the fully resolved scenario, TOML
    meta/model        the MJCF text of the vehicle, models/remus100/remus100.xml
    meta/params       the parameter table in force, TOML
    meta/versions     auv_mj, MuJoCo, rerun and numpy versions, and the seed, JSON
Every trajectory column (true state, estimates, set-point, actuators, xi and P, current,
sensor readings, the navigation filter's estimate) is a time series state/<column> on the
`sim_time` timeline, one row per logged step (NaN where a value does not exist yet, e.g. an
estimate before the first reading, or the realistic sensors of an ideal run); world/navigation
is the filter's position.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .paths import model_xml

TIMELINE = "sim_time"
HULL_HALF = (0.665, 0.0955, 0.0955)         # m: L/2, D/2, D/2
FORMAT = 1                                   # bump when the layout below changes incompatibly
# every trajectory column is logged as state/<column>; these views pick from them
VIEWS = {
    "position error (m)": ["err_x", "err_y", "err_z", "err_norm"],
    "estimate vs truth (m)": ["x", "x_hat", "y", "y_hat", "z", "z_hat"],
    "thrust (N)": ["thrust", "thrust_cmd"],
    "gimbal and fins (rad)": ["gimbal_yaw", "gimbal_pitch", "rudder_upper", "rudder_lower",
                              "plane_port", "plane_starboard"],
    "probability gain xi, P": ["xi", "P"],
    "current (m/s, NED)": ["cx", "cy", "cz"],
    "navigation error (m)": ["nav_err_x", "nav_err_y", "nav_err_z", "nav_err_norm"],
}


def blueprint(compare: bool = False) -> rrb.Blueprint:
    def contents(names):
        out = [f"+ /state/{n}" for n in names]
        if compare:                             # replay: the recorded run beside the replayed one
            out += [f"+ /recorded/state/{n}" for n in names]
        return out
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(name="vehicle (NED)", origin="world"),
            rrb.Vertical(*(rrb.TimeSeriesView(name=name, contents=contents(cols))
                           for name, cols in VIEWS.items())),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def columns_of(log: np.ndarray) -> dict[str, np.ndarray]:
    from .logschema import COL
    cols = {name: log[:, i] for name, i in COL.items()}
    for ax in "xyz":
        cols[f"err_{ax}"] = cols[ax] - cols[f"{ax}_ref"]
    cols["err_norm"] = np.sqrt(cols["err_x"] ** 2 + cols["err_y"] ** 2 + cols["err_z"] ** 2)
    for ax in "xyz":                     # the navigation filter's (NaN without one)
        cols[f"nav_err_{ax}"] = cols[f"nav_{ax}"] - cols[ax]
    cols["nav_err_norm"] = np.sqrt(cols["nav_err_x"] ** 2 + cols["nav_err_y"] ** 2 + cols["nav_err_z"] ** 2)
    return cols


def write(path: str | Path, result, quat: np.ndarray | None = None, extra_series: dict | None = None,
          compare: bool = False, frames=()) -> None:
    """Write `result` (a runner.RunResult) to `path` as an .rrd file. `extra_series` maps
    entity -> (t, values) for additional scalar series (replay logs the recorded run so)."""
    import mujoco
    import tomli_w

    from . import __version__
    from .frames import euler_to_quat

    log = result.log
    cols = columns_of(log)
    t = cols["t"]
    rec = rr.RecordingStream("auv_mj", recording_id=f"{result.scenario['name']}-{result.scenario['seed']}")
    rec.save(str(path), default_blueprint=blueprint(compare))
    time_col = [rr.TimeColumn(TIMELINE, duration=t)]

    rec.log("world", rr.ViewCoordinates.FRD, static=True)
    rec.log("meta/scenario", rr.TextDocument(tomli_w.dumps(_tomlable(result.scenario))), static=True)
    damping = result.scenario.get("vehicle", {}).get("damping", "estimated")
    rec.log("meta/model", rr.TextDocument(model_xml(damping).read_text()), static=True)
    rec.log("meta/params", rr.TextDocument(tomli_w.dumps(dict(result.params))), static=True)
    rec.log("meta/versions", rr.TextDocument(json.dumps({
        "auv_mj": __version__, "mujoco": mujoco.__version__, "rerun": rr.__version__,
        "numpy": np.__version__, "seed": result.scenario["seed"], "format": FORMAT, "kind": "vehicle",
    })), static=True)
    rec.log("world/vehicle/hull", rr.Ellipsoids3D(half_sizes=[HULL_HALF], colors=[(230, 190, 30)],
                                                   fill_mode="solid"), static=True)
    if len(t) == 0:
        return
    if quat is None:
        quat = np.array([euler_to_quat(*e) for e in zip(cols["phi"], cols["theta"], cols["psi"])])
    pos = np.stack([cols["x"], cols["y"], cols["z"]], axis=1)
    rec.send_columns("world/vehicle", indexes=time_col, columns=rr.Transform3D.columns(
        translation=pos, quaternion=quat[:, [1, 2, 3, 0]]))          # rerun: x, y, z, w
    # thrust arrow at the propeller, body frame: force direction, 2 cm per newton
    a, b, T = cols["gimbal_yaw"], cols["gimbal_pitch"], cols["thrust"]
    d = np.stack([np.cos(a) * np.cos(b), np.sin(a) * np.cos(b), -np.sin(b)], axis=1)
    origins = np.tile([-0.72, 0.0, 0.0], (len(t), 1))
    rec.send_columns("world/vehicle/thrust", indexes=time_col, columns=rr.Arrows3D.columns(
        vectors=0.02 * T[:, None] * d, origins=origins))
    ref = np.stack([cols["x_ref"], cols["y_ref"], cols["z_ref"]], axis=1)
    rec.send_columns("world/setpoint", indexes=time_col, columns=rr.Points3D.columns(positions=ref, radii=np.full(len(t), 0.08)))
    cur = np.stack([cols["cx"], cols["cy"], cols["cz"]], axis=1)
    rec.send_columns("world/current", indexes=time_col, columns=rr.Arrows3D.columns(
        vectors=5.0 * cur, origins=pos))
    est = np.stack([cols["x_hat"], cols["y_hat"], cols["z_hat"]], axis=1)
    if np.isfinite(est).any():
        rec.send_columns("world/estimate", indexes=time_col, columns=rr.Points3D.columns(positions=est, radii=np.full(len(t), 0.05)))
    nav = np.stack([cols["nav_x"], cols["nav_y"], cols["nav_z"]], axis=1)
    if np.isfinite(nav).any():
        rec.send_columns("world/navigation", indexes=time_col, columns=rr.Points3D.columns(
            positions=nav, radii=np.full(len(t), 0.05), colors=np.tile([40, 200, 120], (len(t), 1))))
    rec.log("world/path", rr.LineStrips3D([pos], colors=[(80, 160, 255)]), static=True)
    from .logschema import REALISTIC_COLUMNS
    optional = {*REALISTIC_COLUMNS, "nav_err_x", "nav_err_y", "nav_err_z", "nav_err_norm"}
    for name, values in cols.items():
        if name in optional and np.isnan(values).all():
            continue                             # an ideal-suite run: no realistic sensors
        if name != "t":
            rec.send_columns(f"state/{name}", indexes=time_col,
                             columns=rr.Scalars.columns(scalars=values))
    for entity, (t_extra, values) in (extra_series or {}).items():
        rec.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE, duration=t_extra)],
                         columns=rr.Scalars.columns(scalars=values))
    for t_frame, jpeg in frames:                 # camera frames of a video export, JPEG bytes
        rec.set_time(TIMELINE, duration=t_frame)
        rec.log("camera/chase", rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))
    rec.flush()


def _tomlable(obj):
    """Drop None values (TOML has no null) recursively."""
    if isinstance(obj, dict):
        return {k: _tomlable(v) for k, v in obj.items() if v is not None}
    return obj
