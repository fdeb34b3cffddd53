"""Logging overhead of rerun: the same trajectory logged per step with `rec.log` vs in columns
with `send_columns`, and the closed loop with and without writing its recording.

The data are the scalar series a recording holds (every trajectory column as state/<column>,
auv_mj.recording.columns_of) of one station_keeping run, logged at the scenario's log rate; both
ways write an .rrd file. The closed-loop comparison runs `auv-mj run`'s path (runner.run, then
outputs.write without figures) with output.recording off and on, interleaved, best of the rounds;
under other load that difference is noisy, and the direct measure is recording.write's own time
as a fraction of the closed loop (the last column of the first table).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import rerun as rr

from auv_mj import outputs, recording, runner, scenario

from .common import table

SCENARIO = "station_keeping"


def _scenario(duration: float, record: bool) -> dict:
    sc = scenario.load(SCENARIO, [f"duration={duration}"])
    sc["output"]["recording"] = record
    sc["output"]["figures"] = False
    return sc


def per_step_log(cols: dict, path: Path) -> float:
    rec = rr.RecordingStream("auv_mj_bench", recording_id="per-step")
    rec.save(str(path))
    names = [n for n in cols if n != "t"]
    t0 = time.perf_counter()
    for i, t in enumerate(cols["t"].tolist()):
        rec.set_time(recording.TIMELINE, duration=t)
        for n in names:
            rec.log(f"state/{n}", rr.Scalars(float(cols[n][i])))
    rec.flush()
    return time.perf_counter() - t0


def columns_log(cols: dict, path: Path) -> float:
    rec = rr.RecordingStream("auv_mj_bench", recording_id="columns")
    rec.save(str(path))
    t0 = time.perf_counter()
    index = [rr.TimeColumn(recording.TIMELINE, duration=cols["t"])]
    for n, values in cols.items():
        if n != "t":
            rec.send_columns(f"state/{n}", indexes=index, columns=rr.Scalars.columns(scalars=values))
    rec.flush()
    return time.perf_counter() - t0


def closed_loop(sc: dict, out: Path) -> float:
    t0 = time.perf_counter()
    outputs.write(out, runner.run(sc))
    return time.perf_counter() - t0


def run(quick: bool = False) -> dict:
    duration = 10.0 if quick else 30.0
    rounds = 2 if quick else 5
    with tempfile.TemporaryDirectory(prefix="auv_mj-bench-") as tmp:
        tmp = Path(tmp)
        result = runner.run(_scenario(duration, False))
        cols = recording.columns_of(result.log)
        rows, series = len(result.log), len(cols) - 1
        per_step = min(per_step_log(cols, tmp / f"p{i}.rrd") for i in range(rounds))
        buffered = min(columns_log(cols, tmp / f"c{i}.rrd") for i in range(rounds))
        t_write = []
        for i in range(rounds):
            t0 = time.perf_counter()
            recording.write(tmp / f"full{i}.rrd", result)
            t_write.append(time.perf_counter() - t0)
        without, with_rec = [], []
        for i in range(rounds):
            without.append(closed_loop(_scenario(duration, False), tmp / f"off{i}"))
            with_rec.append(closed_loop(_scenario(duration, True), tmp / f"on{i}"))
    steps = round(duration / result.scenario["dt"])
    loop_per_row = min(without) / rows
    res = {
        "scenario": SCENARIO, "duration_s": duration, "logged_rows": rows, "series": series, "rounds": rounds,
        "per_step_log_s": per_step, "send_columns_s": buffered,
        "per_step_log_us_per_row": 1e6 * per_step / rows, "send_columns_us_per_row": 1e6 * buffered / rows,
        "per_step_over_columns": per_step / buffered,
        "recording_write_s": min(t_write),
        "closed_loop_without_recording_s": min(without), "closed_loop_with_recording_s": min(with_rec),
        "recording_overhead_fraction": min(with_rec) / min(without) - 1.0,
        "per_step_log_overhead_fraction": per_step / min(without),
        "closed_loop_us_per_step": 1e6 * min(without) / steps,
    }
    print(table(["way of logging the same data", "s total", "us per logged row", "% of the closed loop"], [
        [f"rec.log per row ({series} scalars a row)", per_step, 1e6 * per_step / rows, 100 * per_step / min(without)],
        ["send_columns, whole run", buffered, 1e6 * buffered / rows, 100 * buffered / min(without)],
        ["recording.write (everything an .rrd holds)", min(t_write), 1e6 * min(t_write) / rows,
         100 * min(t_write) / min(without)],
    ], f"Rerun logging, {SCENARIO} {duration:g} s at {result.scenario['output']['log_rate']:g} Hz: {rows} rows "
       f"x {series} series (closed loop: {1e6 * loop_per_row:.0f} us per logged row)"))
    print()
    print(table(["closed loop (runner.run + outputs.write)", "s (best)", "overhead"], [
        ["recording off", min(without), ""],
        ["recording on (buffered send_columns)", min(with_rec), f"{100 * res['recording_overhead_fraction']:+.1f} %"],
    ]))
    return res
