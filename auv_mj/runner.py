"""The one scenario runner: used by `auv-mj run`, the tests, replay, the dm_control environment
and campaigns alike.

    result = run(scenario)            # scenario: a resolved dict (auv_mj.scenario.load)

Each physics step: sensors sample the true state (when a channel is due), the autopilot runs
once per control period on the readings only, the thruster limits apply, MuJoCo and the
hydrodynamic plugins step. Every `1/log_rate` s one row of the trajectory is logged into
preallocated arrays. Random streams (current, sensors, probability gain) are spawned from the
scenario seed, so the same seed gives the same disturbance whatever the controller, and the
same run bit for bit. A diverging run (non-finite state, runaway speed, MuJoCo's bad-acceleration
reset) stops early with `diverged` set; what was logged up to then is kept.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from . import __version__
from .control.allocation import ActuatorCommand, AllocationGains
from .control.autopilot import Autopilot, AutopilotConfig
from .hydro import OceanCurrent
from .reference import Path as ReferencePath
from .sensors import ChannelSpec, SensorSuite
from .thruster import Thruster
from .vehicle import Vehicle

COLUMNS = (
    "t",
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
    "x_hat", "y_hat", "z_hat", "vx_hat", "vy_hat", "vz_hat",
    "x_ref", "y_ref", "z_ref",
    "thrust", "gimbal_yaw", "gimbal_pitch", "rudder_upper", "rudder_lower", "plane_port", "plane_starboard",
    "xi", "P",
    "cx", "cy", "cz",
    "thrust_cmd", "saturated",
    "meas_x", "meas_y", "meas_z", "meas_phi", "meas_theta", "meas_psi", "meas_p", "meas_q", "meas_r",
)
COL = {name: i for i, name in enumerate(COLUMNS)}
UNITS = {"t": "s", "x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad",
         "u": "m/s", "v": "m/s", "w": "m/s", "p": "rad/s", "q": "rad/s", "r": "rad/s",
         "thrust": "N", "thrust_cmd": "N", "cx": "m/s", "cy": "m/s", "cz": "m/s"}


@dataclass
class RunResult:
    scenario: dict
    log: np.ndarray                       # (rows, len(COLUMNS)) at the log rate
    metrics: dict
    diverged: str | None = None           # why the run stopped early, or None
    params: dict = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        return self.log[:, COL[name]]


def _ratio(rate: float, dt: float, key: str) -> int:
    n = 1.0 / (rate * dt)
    k = int(round(n))
    if k < 1 or abs(n - k) > 1e-6 * n:
        from .schema import ConfigError
        raise ConfigError(None, key, f"1/({key} * dt) must be a whole number of physics steps, got {n:g}")
    return k


def autopilot_config(ctrl: dict) -> AutopilotConfig:
    alloc = AllocationGains(**ctrl["allocation"])
    kw = {k: v for k, v in ctrl.items() if k not in ("kind", "allocation")}
    kind = ctrl["kind"]
    return AutopilotConfig(kind=kind, allocation=alloc, **kw)


def run(sc: dict, progress=None) -> RunResult:
    """Simulate a resolved scenario. `progress(fraction)` is called now and then if given."""
    wall0 = time.perf_counter()
    dt = sc["dt"]
    n_steps = int(round(sc["duration"] / dt))
    n_log = _ratio(sc["output"]["log_rate"], dt, "output.log_rate")
    ctrl = sc["controller"]
    closed_loop = ctrl["kind"] != "none"
    n_ctrl = _ratio(ctrl["rate"], dt, "controller.rate") if closed_loop else 0

    ss = np.random.SeedSequence(sc["seed"])
    rng_current, rng_sensors, rng_control = (np.random.default_rng(s) for s in ss.spawn(3))

    veh_cfg = sc["vehicle"]
    vehicle = Vehicle(params=veh_cfg["params"], effects=veh_cfg["effects"], added_mass=veh_cfg["added_mass"])
    params = dict(vehicle.params)
    phys = vehicle.physics(dt=dt)
    cur = sc["current"]
    phys.current = OceanCurrent(cur["kind"], mean=cur["mean"], sigma=cur["sigma"], mu=cur["mu"],
                                limit=cur["limit"], rng=rng_current)
    ol = sc["open_loop"]
    phys.reset(sc["initial"]["eta"], sc["initial"]["nu"], fins=ol["fins"] if not closed_loop else np.zeros(4))
    sensors = SensorSuite({name: ChannelSpec(**spec) for name, spec in sc["sensors"].items()}, rng_sensors)
    reference = ReferencePath(sc["reference"]["points"], sc["reference"]["speed"])
    thruster = Thruster(phys)
    if closed_loop:
        pilot = Autopilot(vehicle.params, autopilot_config(ctrl), reference, rng_control)
        cmd = ActuatorCommand()
    else:
        pilot = None
        phys.body_wrench = [float(x) for x in ol["body_wrench"]]
        cmd = ActuatorCommand(ol["thrust"], ol["gimbal"][0], ol["gimbal"][1], tuple(ol["fins"]))

    rows = n_steps // n_log + 1
    log = np.full((rows, len(COLUMNS)), np.nan)
    d, idx = phys.data, phys.idx
    est = np.full(6, np.nan)
    xi, P, saturated = 1.0, 1.0, 0.0
    impulse = energy = on_time = 0.0
    n_ctrl_steps = n_sat = 0
    max_speed = sc["output"]["max_speed"]
    bad_qacc = mujoco.mjtWarning.mjWARN_BADQACC
    diverged = None
    row = 0
    next_progress = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        logging = k % n_log == 0
        if logging or t + 1e-12 >= sensors.next_due:
            eta, nu = phys.eta(), phys.nu()
            sensors.update(t, eta, nu)
        if logging:
            if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(nu))):
                diverged = f"non-finite state at t = {t:.3f} s"
            elif math.sqrt(nu[0] ** 2 + nu[1] ** 2 + nu[2] ** 2) > max_speed:
                diverged = f"speed above output.max_speed = {max_speed} m/s at t = {t:.3f} s"
            elif d.warning[bad_qacc].number:
                diverged = f"MuJoCo reported a bad acceleration (instability) before t = {t:.3f} s"
            if diverged:
                break
            p_ref = reference(t)[0]
            r = sensors.reading()
            meas = [*(r["position"] if r["position"] is not None else (np.nan,) * 2),
                    *(r["depth"] if r["depth"] is not None else (np.nan,)),
                    *(r["attitude"] if r["attitude"] is not None else (np.nan,) * 3),
                    *(r["angular_rate"] if r["angular_rate"] is not None else (np.nan,) * 3)]
            qp = d.qpos
            log[row] = (t, *eta, *nu, *est, *p_ref,
                        d.act[0], qp[idx.gimbal_qpos[0]], qp[idx.gimbal_qpos[1]],
                        *(qp[i] for i in idx.fin_qpos), xi, P, *phys.current.velocity,
                        d.ctrl[idx.act_thrust], saturated, *meas)
            row += 1
            if progress is not None and t >= next_progress:
                progress(t / sc["duration"])
                next_progress += sc["duration"] / 100
        if k == n_steps:
            break
        if closed_loop and k % n_ctrl == 0:
            out = pilot.step(t, sensors.reading())
            if out is not None:
                cmd, xi, P = out.command, out.xi, out.P
                est = out.estimate
                saturated = float(out.saturated)
                n_ctrl_steps += 1
                n_sat += out.saturated
        thruster.apply(cmd, dt)
        T = float(d.act[0])
        impulse += abs(T) * dt
        energy += T * T * dt
        if d.ctrl[idx.act_thrust] != 0.0:
            on_time += dt
        phys.step()
    log = log[:row]
    wall = time.perf_counter() - wall0
    sim_time = float(log[-1, 0]) if row else 0.0
    from .metrics import run_metrics
    metrics = run_metrics(log, sc, thrust_impulse=impulse, thrust_energy=energy, on_time=on_time,
                          saturation_fraction=(n_sat / n_ctrl_steps if n_ctrl_steps else 0.0),
                          wall_time=wall, sim_time=sim_time)
    metrics["diverged"] = diverged
    metrics["auv_mj_version"] = __version__
    return RunResult(sc, log, metrics, diverged, params)
