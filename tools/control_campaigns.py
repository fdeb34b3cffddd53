"""The closed-loop result tables of README.md and docs/control.md: every configuration of issue 9
as an `auv-mj campaign` over seeds 1-8, then one table (mean, 95 % interval, worst, settled).

    python tools/control_campaigns.py [--out out/control] [--only NAME ...] [--table-only]
                                      [--seed-start K] [--held-out DIR] [--suite realistic]

`--seed-start 11 --out OTHER_DIR` runs the same rows on seeds 11-18, on which no gain or design
choice was set (give it its own directory: each table reads the seeds its summary names);
`--held-out DIR` adds such a campaign's mean and interval to the table as a column.
Reruns skip finished seeds (the campaign's own resume); the table goes to OUT/table.md and
OUT/table.json. Each row names its scenario and overrides, so any row can be rerun by hand.
`--suite realistic` runs the station-keeping rows on station_keeping_usbl_dvl instead: the same
currents and seeds, the sensors a REMUS-100-class vehicle carries and the navigation filter.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

SPEEDS = (0.1, 0.2, 0.35, 0.5)
# bearing the current comes from, relative to the bow of the initial heading (psi = pi, facing
# south): the water then flows toward the bearing `rel` in the earth frame (see station_keeping)
BEARINGS = {"ahead": 0.0, "abeam": 90.0, "quartering": 135.0, "astern": 180.0}
MODEL_ERROR = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot", "Y_rdot", "N_vdot",
               "Z_qdot", "M_wdot", "X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr", "Y_rr",
               "Z_qq", "M_ww", "N_vv")


def current(U: float, bearing: str) -> str:
    a = math.radians(BEARINGS[bearing])
    return f"current.mean=[{U * math.cos(a):.4f},{U * math.sin(a):.4f},0.0]"


def configs(suite: str = "ideal") -> list[tuple[str, list[str], list[str]]]:
    """(name, scenarios, overrides). suite "realistic": the station-keeping rows only, on
    station_keeping_usbl_dvl (USBL, DVL, IMU, heading, pressure, the navigation filter)."""
    def station(scenario):
        rows = [("still water", [scenario], ["current.mean=[0.0,0.0,0.0]"])]
        for U in SPEEDS:
            for b in BEARINGS:
                rows.append((f"{U} m/s {b}", [scenario], [current(U, b)]))
        return rows
    if suite == "realistic":
        return station("station_keeping_usbl_dvl")
    from auv_mj.params import defaults
    p = defaults()
    rows = station("station_keeping")
    rows.append(("1 Hz fixes, 0.15 m", ["station_keeping"],
                 ["sensors.position.rate=1.0", "sensors.position.noise=0.15"]))
    for f, tag in ((1.2, "+20 %"), (0.8, "-20 %")):
        rows.append((f"model {tag}", ["station_keeping"],
                     [f"controller.model.{k}={p[k] * f!r}" for k in MODEL_ERROR]))
    rows.append(("probability gain vs continuous", ["station_keeping", "station_keeping_continuous"], []))
    rows.append(("PID", ["station_keeping_pid"], []))
    # a trim error (the plant 1 N off neutral, the controller's model neutral): in flight, at a
    # speed between the branches, hovering (docs/control.md, "A steady vertical load")
    for B, U in ((1.0, 0.5), (-1.0, 0.35), (1.0, 0.2)):
        rows.append((f"1 N {'buoyant' if B > 0 else 'heavy'}, {U} m/s ahead", ["station_keeping"],
                     [f"vehicle.params.B_minus_W={B}", current(U, "ahead")]))
    rows.append(("depth change 0.1 m/s", ["depth_change"], []))
    rows.append(("depth change in transit, 1.0 m/s", ["depth_change_transit"], []))
    rows.append(("waypoints 1.0 m/s, 0.2 cross", ["waypoints"], []))
    for U in SPEEDS:
        rows.append((f"azimuthing {U} m/s ahead", ["station_keeping"],
                     ["vehicle.thruster=azimuthing", current(U, "ahead")]))
    rows.append(("azimuthing still water", ["station_keeping"],
                 ["vehicle.thruster=azimuthing", "current.mean=[0.0,0.0,0.0]"]))
    return rows


def station_error(m: dict) -> float | None:
    """A station-keeping run's error (m): the rms after settling for a run settled by half-time,
    over the second half otherwise (auv_mj.metrics.station_error; from older metrics.json too)."""
    from auv_mj.metrics import station_error as error
    return error(m)


def settled_within(m: dict, t: float = 120.0) -> bool:
    return bool(m["settled"]) and m["settling_time_s"] <= t


def slug(name: str) -> str:
    name = name.replace("+", "plus").replace("-", "minus")
    return "".join(c if c.isalnum() else "_" for c in name).strip("_")


def _interval(e) -> str:
    return f"{e[0]:.3f} [{e[1][0]:.3f}, {e[1][1]:.3f}]" if e else "n/a"


def collect(out_dir: Path, rows) -> tuple[list, list]:
    """The table's rows from the campaigns under out_dir: (rows, paired differences)."""
    from auv_mj.campaign import describe, paired
    table, out = [], []
    keys = ("rms_position_error_m", "rms_cross_track_error_m", "thrust_energy", "duty_cycle")
    for name, scen, over in rows:
        f = out_dir / slug(name) / "summary.json"
        if not f.exists():
            continue
        s = json.loads(f.read_text())
        errors = {}
        for sc in scen:
            per = s["per_scenario"][sc]
            # the campaign's own seeds only (another campaign's in the same directory would mix)
            runs = [out_dir / slug(name) / sc / f"seed_{k}" / "metrics.json" for k in s["seeds"]]
            # (and its completed runs, as the summary's statistics: a diverged run is counted
            # apart, in the campaign's failures)
            found = {k: json.loads(r.read_text()) for k, r in zip(s["seeds"], runs) if r.exists()}
            found = {k: m for k, m in found.items() if not m.get("diverged")}
            ms = list(found.values())
            path = ms and ms[0].get("rms_cross_track_error_m") is not None
            if path:                       # a path: judged by the cross-track error (issue 9)
                rms = [m["rms_cross_track_error_m"] for m in ms]
            else:
                rms = [station_error(m) for m in ms]
            errors[sc] = dict(zip(found, rms))
            row = {"row": name, "scenario": sc, "overrides": over, "n": len(ms),
                   "settled": sum(settled_within(m) for m in ms),
                   "settled_any": sum(bool(m["settled"]) for m in ms),
                   "worst_rms": max(rms) if rms else None, "path": bool(path)}
            for k in keys:
                v = per["metrics"].get(k)
                if v and v.get("mean") is not None:
                    row[k] = (v["mean"], v["ci95"])
            # the error column: the same per-seed value as the worst seed (after settling for a run
            # settled by half-time, else the second half; a path's cross-track error)
            d = describe(rms)
            if d["mean"] is not None:
                row["error"] = (d["mean"], d["ci95"])
            table.append(row)
        if "paired" in s and s["paired"]:
            # (the table's error paired by seed too: older campaigns' summaries lack it)
            a, b = s["paired"][0]["a"], s["paired"][0]["b"]
            out.append((name, s["paired"], {"a": a, "b": b, "error": paired(errors[a], errors[b])}))
    return table, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/control"))
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--seed-start", type=int, default=1)
    ap.add_argument("--held-out", type=Path, default=None,
                    help="a campaign directory on other seeds, shown as a column beside")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", nargs="*", default=None, help="run only these rows (by slug)")
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--suite", choices=("ideal", "realistic"), default="ideal",
                    help="realistic: the station-keeping rows on the USBL/DVL suite and the "
                         "navigation filter (station_keeping_usbl_dvl)")
    a = ap.parse_args(argv)
    rows = configs(a.suite)
    if not a.table_only:
        for name, scen, over in rows:
            if a.only and slug(name) not in a.only:
                continue
            cmd = ["auv-mj", "campaign", *scen, "--seeds", str(a.seeds), "--seed-start",
                   str(a.seed_start), "--workers", str(a.workers), "--out", str(a.out / slug(name))]
            for o in over:
                cmd += ["--set", o]
            print(" ".join(cmd), flush=True)
            subprocess.run(cmd, check=False)
    table, out = collect(a.out, rows)
    held = {}
    if a.held_out is not None:
        held = {(r["row"], r["scenario"]): r for r in collect(a.held_out, rows)[0]}
        if not held:
            print(f"warning: no campaign rows under {a.held_out}", file=sys.stderr)
    head = ("| configuration | scenario | rms error from settling or half-time [m], mean [95 % CI] | "
            "worst seed [m] | "
            "settled within 120 s | thrust energy [N^2 s] | duty |")
    rule = "|---|---|---|---|---|---|---|"
    if held:
        head += " held-out seeds: mean [95 % CI], worst [m] |"
        rule += "---|"
    lines = [head, rule]
    for r in table:
        e = r.get("error")
        en = r.get("thrust_energy")
        du = r.get("duty_cycle")
        label = "cross-track " if r.get("path") else ""
        line = (f"| {r['row']} | {r['scenario']} | {label}{_interval(e)} | {r['worst_rms']:.3f} | "
                f"{r['settled']}/{r['n']} ({r['settled_any']} ever) | "
                f"{en[0]:.0f} | {du[0]:.2f} |")
        if held:
            h = held.get((r["row"], r["scenario"]))
            line += f" {_interval(h.get('error'))}, {h['worst_rms']:.3f} |" if h else " n/a |"
        lines.append(line)
    (a.out / "table.md").write_text("\n".join(lines) + "\n")
    record = {"rows": table, "paired": out}
    if held:
        record["held_out"] = list(held.values())
    (a.out / "table.json").write_text(json.dumps(record, indent=1))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
