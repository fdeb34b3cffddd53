"""`auv-mj compare DIR1 DIR2 ...`: the metrics of several runs side by side; writes compare.md."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import BadInput

ROWS = ("status", "settled", "settling_time_s", "rms_position_error_m", "max_position_error_m",
        "rms_position_error_second_half_m", "rms_station_error_m", "rms_cross_track_error_m",
        "max_cross_track_error_m", "thrust_impulse_Ns", "thrust_energy", "thruster_on_time_s",
        "duty_cycle", "mean_P", "saturation_fraction", "peak_thrust_N", "realtime_factor")


def add_parser(sub) -> None:
    p = sub.add_parser("compare", help="compare the metrics of runs", description=__doc__)
    p.add_argument("runs", nargs="+", type=Path, help="output folders of auv-mj run")
    p.add_argument("--out", type=Path, default=Path("compare.md"), help="markdown table to write")
    p.set_defaults(func=run)


def table(runs: list[Path]) -> str:
    cols = []
    for d in runs:
        mfile, sfile = d / "metrics.json", d / "scenario.toml"
        if not mfile.is_file():
            raise BadInput(f"{d}: no metrics.json (is it an auv-mj run folder?)")
        try:
            metrics = json.loads(mfile.read_text())
        except json.JSONDecodeError as exc:
            raise BadInput(f"{mfile}: not valid JSON ({exc})") from None
        if not isinstance(metrics, dict):
            raise BadInput(f"{mfile}: not the metrics of an auv-mj run (expected a JSON object)")
        metrics = {**metrics, "status": status(metrics)}
        if metrics["status"] != "ok":        # (older runs said "settled" of a diverged run)
            metrics["settled"] = False
        if "rms_station_error_m" not in metrics:   # (an older run's: from its other fields)
            from ..metrics import station_error
            try:
                metrics["rms_station_error_m"] = station_error(metrics)
            except (KeyError, TypeError):
                pass
        label = d.name
        if sfile.is_file():
            import tomllib
            try:
                sc = tomllib.loads(sfile.read_text())
            except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
                raise BadInput(f"{sfile}: not valid TOML ({exc})") from None
            label = f"{d.name} ({sc.get('controller', {}).get('kind', '?')}, seed {sc.get('seed', '?')})"
        cols.append((label, metrics))
    lines = ["| metric | " + " | ".join(c[0] for c in cols) + " |",
             "| --- |" + " --- |" * len(cols)]
    for key in ROWS:
        lines.append(f"| {key} | " + " | ".join(_cell(m.get(key)).replace("|", "/") for _, m in cols) + " |")
    return "\n".join(lines) + "\n"


def status(m: dict) -> str:
    """ok, or why the run did not complete: its metrics describe only the part simulated."""
    if m.get("failed"):
        return f"FAILED: {m['failed']}"
    if m.get("interrupted"):
        return "INTERRUPTED"
    if m.get("diverged"):
        return f"DIVERGED: {m['diverged']}"
    return "ok"


def _cell(v) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def run(args) -> int:
    text = table(args.runs)
    print(text, end="")
    try:
        args.out.write_text(text)
    except OSError as exc:
        raise BadInput(f"--out {args.out}: cannot write ({exc.strerror or exc})") from None
    return 0
