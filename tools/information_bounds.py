"""What the closed loop would hold if it knew what it estimates: an experiment, not a controller.

The shipped autopilot never reads the plant. Here, for a measured bound, it is given some of the
plant's truth in place of its estimates, on the campaign's station-keeping rows and seeds:

* estimate      as shipped;
* true_current  the current c^ and the flow speed along the hull u_r from the plant's current
                (FlowEstimate still runs; its output is replaced);
* true_state    the position and velocity the law acts on from the plant (the observer still
                runs and gives the disturbance d^);
* true_both     both.

A row that a variant does not improve is not bounded by that estimate. Each run is the
campaign's (`auv-mj campaign` metric: rms after settling, or over the second half of a run that
never settles). docs/control.md, history 20, has the table and what it shows.

    python tools/information_bounds.py --seeds 1-8,11-18 --rows still 0.2:ahead --json out.json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor

# the campaign table's bearings, current overrides and error (tools/control_campaigns.py)
from control_campaigns import BEARINGS, current, settled_within, station_error

VARIANTS = ("estimate", "true_current", "true_state", "true_both")
_MODE = {"variant": "estimate", "phys": None}


def _install() -> None:
    """Patch the runner and the flow estimate once per process; _MODE selects the variant."""
    from auv_mj import runner
    from auv_mj.control import estimation
    from auv_mj.frames import body_to_ned, rot, rot_t

    init, inputs, update = (runner.Simulation.__init__, runner.Simulation.controller_inputs,
                            estimation.FlowEstimate.update)

    def sim_init(self, *a, **k):
        init(self, *a, **k)
        _MODE["phys"] = self.phys

    def controller_inputs(self):
        readings, stamps, nav = inputs(self)
        if _MODE["variant"] in ("true_state", "true_both"):
            eta, nu = self.phys.state()
            R = body_to_ned(float(eta[3]), float(eta[4]), float(eta[5]))
            nav = ([float(x) for x in eta[0:3]], rot(R, [float(x) for x in nu[0:3]]))
        return readings, stamps, nav

    def flow_update(self, phi, theta, psi, R, v, d, dt, *a, **k):
        c, u_r = update(self, phi, theta, psi, R, v, d, dt, *a, **k)
        if _MODE["variant"] in ("true_current", "true_both"):
            c = self.current = tuple(_MODE["phys"].current.now)
            u_r = abs(rot_t(R, [v[0] - c[0], v[1] - c[1], v[2] - c[2]])[0])
        return c, u_r

    runner.Simulation.__init__ = sim_init
    runner.Simulation.controller_inputs = controller_inputs
    estimation.FlowEstimate.update = flow_update


def _overrides(row: str) -> list[str]:
    if row == "still":
        return ["current.mean=[0.0,0.0,0.0]"]
    U, bearing = row.split(":")
    return [current(float(U), bearing)]


def _one(task) -> dict:
    variant, row, seed = task
    from auv_mj import runner
    from auv_mj.scenario import load
    if _MODE.get("installed") is None:
        _install()
        _MODE["installed"] = True
    _MODE["variant"] = variant
    m = runner.run(load("station_keeping", _overrides(row), seed=seed)).metrics
    return {"variant": variant, "row": row, "seed": seed, "rms_m": station_error(m),
            "settled_120s": settled_within(m), "thrust_energy": m["thrust_energy"]}


def _seeds(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", default="1-8,11-18", help="e.g. 1-8,11-18")
    ap.add_argument("--rows", nargs="+", default=["still", "0.1:ahead", "0.2:ahead", "0.35:ahead"],
                    help="still, or SPEED:BEARING with BEARING one of " + ", ".join(BEARINGS))
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None, help="write every run's result here")
    a = ap.parse_args(argv)
    for r in a.rows:
        if r == "still":
            continue
        speed, _, bearing = r.partition(":")
        try:
            ok = bearing in BEARINGS and math.isfinite(float(speed))
        except ValueError:
            ok = False
        if not ok:
            ap.error(f"--rows: {r!r} is not 'still' or SPEED:BEARING (SPEED in m/s)")
    try:
        seeds = _seeds(a.seeds)
    except ValueError:
        ap.error(f"--seeds: {a.seeds!r} is not a list of seeds such as 1-8,11-18")
    tasks = [(v, r, s) for r in a.rows for v in a.variants for s in seeds]
    with ProcessPoolExecutor(a.workers) as ex:
        res = list(ex.map(_one, tasks))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    print("| row | " + " | ".join(a.variants) + " |")
    print("|---|" + "---|" * len(a.variants))
    for r in a.rows:
        cells = []
        for v in a.variants:
            x = [q for q in res if q["row"] == r and q["variant"] == v]
            mean = sum(q["rms_m"] for q in x) / len(x)
            cells.append(f"{mean:.3f} ({sum(q['settled_120s'] for q in x)}/{len(x)})")
        print(f"| {r} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
