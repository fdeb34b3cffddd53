"""What the closed loop would hold if it knew what it estimates: an experiment, not a controller.

The shipped autopilot never reads the plant. Here, for a measured bound, it is given some of the
plant's truth in place of its estimates, on the campaign's station-keeping rows and seeds:

* estimate      as shipped;
* true_current  the current c^ and the flow speed along the hull u_r from the plant's current
                (FlowEstimate and the current filter still run; their current is replaced);
* kalman_current  the current filter's current replaced by the plant's plus an error of the
                size the best estimate from the fixes would have (`kalman_bound`): a
                Gauss-Markov error per NED axis of its sd and correlation rate, seeded by the
                run's seed, independent of the loop (pessimistic there: a filter's errors are
                not);
* true_state    the position and velocity the law acts on from the plant (the observer still
                runs and gives the disturbance d^);
* true_both     both;
* told_force    the observer told the nominal hull force across the hull (cross-flow lift and
                drag, the rotation's and the rudder's force) at its velocity and the estimated
                current c^, as if it were thrust: d^ then holds only the rest (Khalil and
                Praly's nominal model f0 in the extended-state observer); the flow estimate puts
                it back before the drag inversion, as it does the transit's lift;
* told_force_true_current  the same at the plant's current: what that observer would hold
                if its model's current were exact;
* told_force_kalman_current  the same at the plant's current plus an error of the size the
                best estimate from the fixes would have (`kalman_bound`): a Gauss-Markov error
                per NED axis of its sd and correlation rate, seeded by the run's seed;
* told_force_filter  a prototype of the estimator that bound asks for: the current from
                `CurrentFilter`, an extended Kalman filter of (p, v, c) in the horizontal plane
                with the nominal hull force in its prediction, run beside the shipped observer
                on the same fixes and the thrust the autopilot tells its observer; the told force
                weighted by 1 - w, the guidance's flight weight (in flight, telling it made the
                yaw depart at 0.5 m/s; history 23).

Since history 25 the shipped autopilot has the current filter and tells its observer the side
force itself; the told_force variants switch it off and measure the loop of history 22 and 23.
A row that a variant does not improve is not bounded by that estimate. Each run is the
campaign's (the tables' error: rms after settling for a run settled by half-time, over the
second half otherwise). docs/control.md, history 20 and 22, has the tables and what they show.

    python tools/information_bounds.py --seeds 1-8,11-18 --rows still 0.2:ahead --json out.json
    python tools/information_bounds.py --kalman
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor

# the campaign table's bearings, current overrides and error (tools/control_campaigns.py)
from control_campaigns import BEARINGS, SPEEDS, current, settled_within, station_error

VARIANTS = ("estimate", "true_current", "kalman_current", "true_state", "true_both", "told_force",
            "told_force_true_current", "told_force_kalman_current", "told_force_filter")
_MODE = {"variant": "estimate", "phys": None, "told": 0.0}


def _install() -> None:
    """Patch the runner and the flow estimate once per process; _MODE selects the variant."""
    from auv_mj import runner
    from auv_mj.control import allocation, autopilot, estimation
    from auv_mj.frames import body_to_ned, rot, rot_t

    init, inputs, update = (runner.Simulation.__init__, runner.Simulation.controller_inputs,
                            estimation.FlowEstimate.update)
    mean_force = allocation.TailAllocation.mean_force

    def sim_init(self, *a, **k):
        init(self, *a, **k)
        _MODE["phys"] = self.phys
        _MODE["told"] = 0.0
        _MODE["err"] = [0.0, 0.0]
        if _MODE["variant"] in ("told_force_kalman_current", "kalman_current"):
            # (from the error's stationary spread, not from none)
            sd, rng = _MODE["kalman"]["c_sd"], _MODE["rng"]
            _MODE["err"] = [sd * float(rng.standard_normal()), sd * float(rng.standard_normal())]

    def controller_inputs(self):
        readings, stamps, nav = inputs(self)
        if _MODE["variant"] in ("true_state", "true_both"):
            eta, nu = self.phys.state()
            R = body_to_ned(float(eta[3]), float(eta[4]), float(eta[5]))
            nav = ([float(x) for x in eta[0:3]], rot(R, [float(x) for x in nu[0:3]]))
        return readings, stamps, nav

    def flow_update(self, phi, theta, psi, R, v, d, dt, across_only=False, q=0.0, r=0.0,
                    scale=1.0, fins=(0.0, 0.0), told=(0.0, 0.0)):
        variant = _MODE["variant"]
        telling = variant.startswith("told_force") and not across_only
        if telling:                      # the side force told over the last period: put back
            told = (told[0] + _MODE["told"], told[1])
        c, u_r = update(self, phi, theta, psi, R, v, d, dt, across_only, q, r, scale, fins, told)
        if variant in ("true_current", "true_both"):
            c = self.current = tuple(_MODE["phys"].current.now)
            u_r = abs(rot_t(R, [v[0] - c[0], v[1] - c[1], v[2] - c[2]])[0])
        _MODE["told"] = 0.0
        if telling:                      # ... and the one for the period ahead, at c^ or the truth
            m = self.model
            cm = c
            if variant == "told_force_filter":
                f = _MODE.get("filter")
                cm = c if f is None or not f.ready else [f.x[4], f.x[5], c[2]]
            elif variant != "told_force":
                cm = list(_MODE["phys"].current.now)
            if variant == "told_force_kalman_current":      # (per control period dt)
                sd, rate, rng, e = _MODE["kalman"]["c_sd"], _MODE["kalman"]["error_rate"], _MODE["rng"], _MODE["err"]
                g = math.exp(-rate * dt)
                for i in (0, 1):
                    e[i] = g * e[i] + sd * math.sqrt(1.0 - g * g) * float(rng.standard_normal())
                cm = [cm[0] + e[0], cm[1] + e[1], cm[2]]
            u, vs, w = rot_t(R, [v[0] - cm[0], v[1] - cm[1], v[2] - cm[2]])
            _MODE["told"] = m.side_force(u, vs, w, q, r, fins[0])
            if variant == "told_force_filter" and _MODE.get("filter") is not None:
                _MODE["told"] *= 1.0 - _MODE["filter"].pilot.guidance.w
        return c, u_r

    step = autopilot.Autopilot.step

    def pilot_step(self, t, readings, stamps=None, nav=None):
        if _MODE["variant"].startswith("told_force"):
            # (these variants tell the observer the side force themselves: the loop without the
            # shipped current filter, as measured in history 22 and 23)
            self.current_filter = None
        if _MODE["variant"] != "told_force_filter":
            return step(self, t, readings, stamps, nav)
        f = _MODE.get("filter")
        if f is None or f.pilot is not self:
            f = _MODE["filter"] = CurrentFilter(self, 1e-5, _MODE["current_sigma"] ** 2)
        att, rate, pos = readings["attitude"], readings["angular_rate"], readings["position"]
        if att is not None and pos is not None:
            f.step(t, float(att[2]), float(rate[2]), pos,
                   None if stamps is None else stamps.get("position"))
        out = step(self, t, readings, stamps, nav)
        if out is not None:
            f.applied(_MODE["told"])
        return out

    def told_mean_force(self, T_mean):
        X, Y, Z = mean_force(self, T_mean)
        return X, Y + _MODE["told"], Z

    filter_current = estimation.CurrentFilter.current

    def current_of_filter(self):
        # (holding station the guidance takes its current from the current filter since
        # history 25: the true current replaces that one too, or the variant changes nothing)
        variant = _MODE["variant"]
        if variant in ("true_current", "true_both", "kalman_current") and _MODE["phys"] is not None:
            c = _MODE["phys"].current.now
            e = (0.0, 0.0)
            if variant == "kalman_current":       # (read once per control period)
                k, rng, e = _MODE["kalman"], _MODE["rng"], _MODE["err"]
                g = math.exp(-k["error_rate"] * _MODE["period"])
                for i in (0, 1):
                    e[i] = g * e[i] + k["c_sd"] * math.sqrt(1.0 - g * g) * float(rng.standard_normal())
            return float(c[0]) + e[0], float(c[1]) + e[1]
        return filter_current.fget(self)

    estimation.CurrentFilter.current = property(current_of_filter)
    runner.Simulation.__init__ = sim_init
    runner.Simulation.controller_inputs = controller_inputs
    estimation.FlowEstimate.update = flow_update
    allocation.TailAllocation.mean_force = told_mean_force
    autopilot.Autopilot.step = pilot_step


class CurrentFilter:
    """The prototype's adapter (an experiment) around `estimation.CurrentFilter`, the extended
    Kalman filter of (p_N, p_E, v_N, v_E, c_N, c_E) with the nominal hull force in its
    prediction: fed per control period the heading, the yaw rate, the fix (when new) and,
    after the autopilot's period, the thrust's acceleration it told its observer (less the
    told side force, which the filter's model computes itself) and the rudder it set. Process
    noise: q_v on v (the forces f0 leaves out), q_c on c (the current's wander); the fixes'
    variance from the scenario."""

    def __init__(self, pilot, q_v: float, q_c: float):
        from auv_mj.control.estimation import CurrentFilter as EKF
        self.pilot, self.m = pilot, pilot.model
        self.ekf = EKF(pilot.model, q_v, q_c, _MODE["fix_noise"] ** 2)
        self.t, self.stamp = None, None
        self.a = [0.0, 0.0]
        self.psi = self.r = self.fin = 0.0

    @property
    def ready(self) -> bool:
        return self.ekf.ready

    @property
    def x(self):
        return self.ekf.x

    def step(self, t, psi, r, pos, stamp):
        if not self.ekf.ready:
            self.ekf.reset(pos)
            self.t, self.stamp, self.psi, self.r = t, stamp, psi, r
            return
        dt, self.t = t - self.t, t
        self.ekf.predict(self.a, self.psi, self.r, self.fin, dt)
        self.psi, self.r = psi, r
        if stamp is None or stamp != self.stamp:         # a new fix
            self.stamp = stamp
            self.ekf.correct(pos)

    def applied(self, told: float) -> None:
        a, cp, sp = self.pilot.a_applied, math.cos(self.psi), math.sin(self.psi)
        ty = told / self.m.m_axis[1]
        self.a = [a[0] + sp * ty, a[1] - cp * ty]
        self.fin = self.pilot._fins[0]


def kalman_bound(U: float, noise: float, rate: float, sigma: float, mu: float) -> dict:
    """The least stationary error of any estimate of the current across the hull from position
    fixes (noise m at rate Hz), at flow speed U (m/s): the Kalman filter of the linear model
    across the flow, p' = v, v' = u + a (c - v), c' = -mu c + sigma w, a = |Y_uv| U / m_y (the
    hull's lift, nominal model; the cross-flow drag's share vanishes at small v), u known
    exactly. Returns the standard deviations (m/s) of the filter's c and v and of the current
    itself. Optimistic: the real loop also has the forces nothing models."""
    import numpy as np
    from scipy.linalg import solve_continuous_are
    from auv_mj.control.nominal import NominalModel
    from auv_mj.params import load_params
    m = NominalModel.from_params(load_params())
    a = abs(m.Y_uv) * U / m.m_axis[1]
    F = np.array([[0.0, 1.0, 0.0], [0.0, -a, a], [0.0, 0.0, -mu]])
    C = np.array([[1.0, 0.0, 0.0]])
    Q = np.diag([1e-14, 1e-14, sigma * sigma])
    P = solve_continuous_are(F.T, C.T, Q, np.array([[noise * noise / rate]]))
    K = P @ C.T / (noise * noise / rate)
    return {"U": U, "c_sd": float(np.sqrt(P[2, 2])), "v_sd": float(np.sqrt(P[1, 1])),
            "current_sd": sigma / math.sqrt(2.0 * mu),
            "error_rate": float(np.abs(np.linalg.eigvals(F - K @ C).real).min())}


def row_overrides(row: str) -> list[str]:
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
    sc = load("station_keeping", row_overrides(row), seed=seed)
    fix, cur = sc["sensors"]["position"], sc["current"]
    _MODE["fix_noise"] = fix["noise"]
    _MODE["current_sigma"] = cur["sigma"][1]
    _MODE["filter"] = None
    _MODE["period"] = 1.0 / sc["controller"]["rate"]
    if variant in ("told_force_kalman_current", "kalman_current"):
        import numpy as np
        U = math.hypot(*cur["mean"][:2])
        # (still water has no flow to lift in: the bound at 0.05 m/s stands for it)
        _MODE["kalman"] = kalman_bound(max(U, 0.05), fix["noise"], fix["rate"], cur["sigma"][1], cur["mu"])
        _MODE["rng"] = np.random.default_rng(10_000 + seed)
    m = runner.run(sc).metrics
    return {"variant": variant, "row": row, "seed": seed, "rms_m": station_error(m),
            "settled_120s": settled_within(m), "thrust_energy": m["thrust_energy"]}


def _seeds(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def checked_rows(ap: argparse.ArgumentParser, rows: list[str], seeds: str) -> list[int]:
    """--rows and --seeds validated (ap.error names the option); the seeds as a list."""
    for r in rows:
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
        return _seeds(seeds)
    except ValueError:
        ap.error(f"--seeds: {seeds!r} is not a list of seeds such as 1-8,11-18")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", default="1-8,11-18", help="e.g. 1-8,11-18")
    ap.add_argument("--rows", nargs="+", default=["still", "0.1:ahead", "0.2:ahead", "0.35:ahead"],
                    help="still, or SPEED:BEARING with BEARING one of " + ", ".join(BEARINGS))
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None, help="write every run's result here")
    ap.add_argument("--kalman", action="store_true",
                    help="print kalman_bound at the campaign's speeds for station_keeping's "
                         "fixes and current, and stop")
    a = ap.parse_args(argv)
    if a.kalman:
        print("| flow speed [m/s] | current across the hull, sd [m/s] | least error of its "
              "estimate [m/s] | of the velocity [m/s] |")
        print("|---|---|---|---|")
        from auv_mj.scenario import load
        sc = load("station_keeping")
        fix, cur = sc["sensors"]["position"], sc["current"]
        for U in SPEEDS:
            k = kalman_bound(U, fix["noise"], fix["rate"], cur["sigma"][1], cur["mu"])
            print(f"| {U} | {k['current_sd']:.3f} | {k['c_sd']:.3f} | {k['v_sd']:.4f} |")
        return 0
    seeds = checked_rows(ap, a.rows, a.seeds)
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
