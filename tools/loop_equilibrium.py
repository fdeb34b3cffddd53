"""Where the station-keeping loop settles, from what its observer is told: an analysis tool.

The observer's d^ takes whatever the plant does beyond the acceleration a_t the observer is
told, so at rest the law's gated output makes up the rest: mean(u) = -mean(a_t - a_cmd), with
a_cmd the acceleration the law asks (its output plus the feed-forward, `ControlOutput.accel_cmd`)
and u = xi (-k1 l1 - k2 l2). So the hull settles off the point by

    l1 = mean(a_t - a_cmd) / (P k1)            (per NED axis; P = 1 without the gate)

whatever the actuators and the hull really do: what is told but not asked (a force the law never
asked for, counted as delivered; the gate's off periods, which take the feed-forward with them)
holds the hull off. This prints that prediction beside the measured mean offset over the second
half of each run, along the mean current, across it and vertically (docs/control.md, history
35). It only reads the autopilot; the loop is the shipped one.

    python tools/loop_equilibrium.py --rows 0.35:ahead --seeds 1-8
"""

from __future__ import annotations

import argparse
import math
import sys
from concurrent.futures import ProcessPoolExecutor

from control_campaigns import BEARINGS
from information_bounds import checked_rows, row_overrides


def _one(task) -> dict:
    row, seed = task
    import numpy as np

    from auv_mj import runner
    from auv_mj.control import autopilot
    from auv_mj.scenario import load
    rec = []
    step = autopilot.Autopilot.step

    def recorded(self, t, readings, stamps=None, nav=None):
        out = step(self, t, readings, stamps, nav)
        if out is not None:
            rec.append((t, *self.a_applied, *out.accel_cmd, out.P, self.gains.k1))
        return out

    autopilot.Autopilot.step = recorded
    try:
        sc = load("station_keeping", row_overrides(row), seed=seed)
        sc["output"]["recording"] = sc["output"]["figures"] = False
        res = runner.run(sc)
    finally:
        autopilot.Autopilot.step = step
    a = np.array(rec)
    half = a[:, 0] >= a[-1, 0] / 2
    P, k1 = a[half, 7].mean(), a[-1, 8]
    predicted = (a[half, 1:4] - a[half, 4:7]).mean(axis=0) / (P * k1)
    t = res.column("t")
    h = t >= t[-1] / 2
    measured = [float(np.mean(res.column(k)[h] - res.column(k + "_ref")[h])) for k in "xyz"]
    cx, cy = float(res.column("cx")[h].mean()), float(res.column("cy")[h].mean())
    n = math.hypot(cx, cy)
    e = (cx / n, cy / n) if n > 1e-3 else (1.0, 0.0)

    def split(v):
        return (v[0] * e[0] + v[1] * e[1], -v[0] * e[1] + v[1] * e[0], v[2])

    return {"row": row, "seed": seed, "predicted": split(predicted), "measured": split(measured),
            "rms_second_half": res.metrics["rms_position_error_second_half_m"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rows", nargs="+", default=["0.35:ahead"],
                    help="still, or SPEED:BEARING with BEARING one of " + ", ".join(BEARINGS))
    ap.add_argument("--seeds", default="1-8", help="e.g. 1-8,11-18")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    seeds = checked_rows(ap, a.rows, a.seeds)
    with ProcessPoolExecutor(a.workers) as ex:
        res = list(ex.map(_one, [(r, s) for r in a.rows for s in seeds]))
    print("| row | seed | along: predicted / measured [m] | across | vertical (down) |")
    print("|---|---|---|---|---|")
    for q in res:
        cells = " | ".join(f"{p:+.3f} / {m:+.3f}" for p, m in zip(q["predicted"], q["measured"]))
        print(f"| {q['row']} | {q['seed']} | {cells} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
