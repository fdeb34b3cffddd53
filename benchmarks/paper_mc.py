"""Time the `auv-mj paper --runs 200` Monte Carlo: paths x steps per second, per controller.

Usage: python benchmarks/paper_mc.py [--runs 200] [--json benchmarks/paper_mc.json]
Runs exactly what the command runs (auv_mj.paper.outputs.reproduce_into) into a temporary
directory, timing each controller's simulation through the progress hook and the output writing
separately. Prints a table and writes JSON. Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from auv_mj.paper.outputs import reproduce_into
from auv_mj.paper.reproduce import n_steps_of
from auv_mj.paper.scenario import DEFAULT_SCENARIO, load_scenario


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", type=Path, default=Path(__file__).with_suffix(".json"))
    args = ap.parse_args()

    sc = load_scenario()
    steps = n_steps_of(sc)
    marks: dict[str, list[float]] = {}

    def progress(name, fraction):
        marks.setdefault(name, []).append(time.perf_counter())

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        reproduce_into(Path(tmp), sc, DEFAULT_SCENARIO, args.seed, args.runs, progress)
        t_end = time.perf_counter()
    total = t_end - t0
    rows = []
    for name, m in marks.items():
        seconds = m[-1] - m[0]
        rows.append({"controller": name, "runs": args.runs, "steps": steps, "seconds": seconds,
                     "path_steps_per_s": args.runs * steps / seconds})
    sim_end = max(m[-1] for m in marks.values())
    result = {"runs": args.runs, "steps": steps, "dt": sc["simulation"]["dt"],
              "duration_s": sc["simulation"]["duration"], "total_seconds": total,
              "writing_seconds": t_end - sim_end, "controllers": rows,
              "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                          "platform": platform.platform()}}

    print(f"{'controller':18s} {'runs':>5s} {'steps':>8s} {'seconds':>8s} {'path-steps/s':>13s}")
    for r in rows:
        print(f"{r['controller']:18s} {r['runs']:5d} {r['steps']:8d} {r['seconds']:8.2f} "
              f"{r['path_steps_per_s']:13.3g}")
    print(f"writing outputs (json, csv, figures, claims): {result['writing_seconds']:.2f} s")
    print(f"total (as `auv-mj paper --runs {args.runs}`): {total:.2f} s")
    args.json.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
