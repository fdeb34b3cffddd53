"""Campaign throughput: runs per minute with 1 and 2 local worker processes.

Short station_keeping runs (60 s simulated; 10 s with --quick) on the same seeds, written to a
temporary folder with `auv_mj.campaign.run` exactly as `auv-mj campaign` does (pool start-up,
outputs and summary included). `acceptance()` is issue 6's check at the shipped scenario
durations: 32 seeds x the three station-keeping scenarios with 1 and with 2 workers (about 11
minutes here; `python -m benchmarks --acceptance`).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from auv_mj import campaign

from .common import table

SCENARIOS = ("station_keeping", "station_keeping_continuous", "station_keeping_pid")


def _spin(n: int) -> float:
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i * i
    return time.perf_counter() - t0


def capacity(n: int = 8_000_000) -> float:
    """How many cores the machine gives two CPU-bound processes just now: the same pure-Python
    loop in 1 process, then in 2 at once, 2 t1 / t2 (2.0 on an idle 2-core machine). A campaign's
    speed-up cannot exceed it; other load on the machine lowers it."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:
        list(pool.map(_spin, [1000, 1000]))                 # start both workers first
        t0 = time.perf_counter()
        list(pool.map(_spin, [n]))
        t1 = time.perf_counter() - t0
        t0 = time.perf_counter()
        list(pool.map(_spin, [n, n]))
        t2 = time.perf_counter() - t0
    return 2 * t1 / t2


def _campaign(scenarios, n_seeds: int, workers: int, overrides=()) -> tuple[float, dict]:
    with tempfile.TemporaryDirectory(prefix="auv_mj-bench-") as tmp:
        t0 = time.perf_counter()
        res = campaign.run(list(scenarios), campaign.seed_list(n_seeds), Path(tmp), workers=workers,
                           overrides=list(overrides))
        wall = time.perf_counter() - t0
    runs = sum(ps["runs"] for ps in res.summary["per_scenario"].values())
    return wall, {"runs": runs, "failed": res.n_failed, "diverged": res.n_diverged,
                  "sum_run_wall_s": sum(o.wall_s for o in res.executed),
                  "sum_run_cpu_s": sum(o.cpu_s for o in res.executed)}


def run(quick: bool = False) -> dict:
    duration = 10.0 if quick else 60.0
    n = 4 if quick else 8
    rounds = 1 if quick else 3
    res = {"scenario": "station_keeping", "duration_s": duration, "runs": n, "rounds": rounds, "workers": {}}
    walls: dict[int, list] = {1: [], 2: []}
    infos: dict[int, dict] = {}
    caps = []
    for _ in range(rounds):                     # interleaved; the best round of each counts
        caps.append(capacity())
        for workers in (1, 2):
            wall, info = _campaign(["station_keeping"], n, workers, [f"duration={duration}"])
            walls[workers].append(wall)
            if wall == min(walls[workers]):
                infos[workers] = info
    rows = []
    for workers in (1, 2):
        wall, info = min(walls[workers]), infos[workers]
        rate = 60.0 * info["runs"] / wall
        res["workers"][str(workers)] = {"wall_s": wall, "wall_s_rounds": walls[workers], "runs_per_minute": rate, **info}
        rows.append([f"{workers} worker{'s' if workers > 1 else ''}", wall, rate,
                     info["sum_run_wall_s"] / info["runs"], info["sum_run_cpu_s"] / info["runs"]])
    speedup = res["workers"]["1"]["wall_s"] / res["workers"]["2"]["wall_s"]
    res["speedup_2_over_1"] = speedup
    res["machine_capacity_2_processes"] = caps
    print(table(["local executor", "wall s (best)", "runs/min", "s per run (in worker)", "CPU s per run"], rows,
                f"Campaign throughput: {n} x station_keeping {duration:g} s simulated, best of {rounds} "
                f"(start-up, outputs and summary included)"))
    print(f"2 workers / 1 worker: {speedup:.2f}x faster; the machine gave two CPU-bound processes "
          f"{', '.join(f'{c:.2f}' for c in caps)} cores in the rounds (2.00 when idle)")
    return res


def _acceptance_one(n_seeds: int, workers: int) -> dict:
    wall, info = _campaign(SCENARIOS, n_seeds, workers)
    res = {"scenarios": list(SCENARIOS), "seeds": n_seeds, "workers": workers, "wall_s": wall,
           "runs_per_minute": 60.0 * info["runs"] / wall, **info,
           "target_s": 300.0, "meets_target": wall < 300.0}
    print(table(["campaign at the shipped durations", "runs", "wall s", "runs/min", "s per run (in worker)"],
                [[f"{n_seeds} seeds x {len(SCENARIOS)} station keeping, {workers} worker{'s' * (workers > 1)}",
                  info["runs"], wall, res["runs_per_minute"], info["sum_run_wall_s"] / info["runs"]]]))
    print(f"target 300 s: {'met' if wall < 300 else f'missed by {wall - 300:.0f} s ({wall / 300:.2f}x)'}; "
          f"CPU time of the runs {info['sum_run_cpu_s']:.0f} s, i.e. {info['sum_run_cpu_s'] / workers:.0f} s "
          f"of wall time on {workers} otherwise idle cores\n")
    return res


def acceptance(n_seeds: int = 32) -> dict:
    """Issue 6's check: 32 seeds x the 3 station-keeping scenarios at their shipped duration, with
    1 worker and with 2 (about 4 + 7 minutes here)."""
    one, two = _acceptance_one(n_seeds, 1), _acceptance_one(n_seeds, 2)
    speedup = one["wall_s"] / two["wall_s"]
    print(f"2 workers / 1 worker: {speedup:.2f}x faster")
    return {"one_worker": one, "two_workers": two, "speedup_2_over_1": speedup}
