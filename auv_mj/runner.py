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

import ctypes
import math
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from . import __version__, plugin
from .build import build_id
from .control.allocation import ActuatorCommand
from .control.autopilot import Autopilot, AutopilotConfig
from .control.design import DesignChoices
from .control.nominal import NominalModel
from .params import load_params
from .hydro import OceanCurrent
from .physics import CURRENT, marine_state
from .reference import Path as ReferencePath
from .sensors import CHANNELS, ChannelSpec, SensorSuite
from .thruster import Thruster
from .logschema import COL, COLUMNS, UNITS  # noqa: F401 - re-exported: runner.COL is public
from .vehicle import Vehicle

# rows of the log held before they go to the sink (trajectory.csv): ~0.4 MB
CHUNK = 1024
# rows of a run's log kept in memory at most (~190 MB; 2.9 h at 50 Hz): a longer run keeps every
# n-th row for its recording and figures, its metrics accumulate over every row (metrics.ErrorStats)
# and trajectory.csv (the sink) still gets every row
MAX_ROWS = 2 ** 19


def _span(first: str, last: str) -> slice:
    return slice(COL[first], COL[last] + 1)


# where observe() writes each part of a row
_ETA, _NU, _EST, _REF = _span("x", "psi"), _span("u", "r"), _span("x_hat", "vz_hat"), _span("x_ref", "z_ref")
_THRUST, _JOINTS, _XI, _P = COL["thrust"], _span("gimbal_yaw", "plane_starboard"), COL["xi"], COL["P"]
_CURRENT, _THRUST_CMD, _SAT = _span("cx", "cz"), COL["thrust_cmd"], COL["saturated"]
_MEAS = (_span("meas_x", "meas_y"), _span("meas_z", "meas_z"), _span("meas_phi", "meas_psi"),
         _span("meas_p", "meas_r"))       # the sensor channels, in sensors.CHANNELS order
# the columns observe() writes as one list, in this order (checked here, once)
_MEAS_N = tuple(sp.stop - sp.start for sp in _MEAS)
_IDEAL_END = _MEAS[-1].stop
_ROW = [slice(0, 1), _ETA, _NU, _EST, _REF, slice(_THRUST, _THRUST + 1), _JOINTS, slice(_XI, _XI + 1),
        slice(_P, _P + 1), _CURRENT, slice(_THRUST_CMD, _THRUST_CMD + 1), slice(_SAT, _SAT + 1), *_MEAS]
assert all(a.stop == b.start for a, b in zip(_ROW, _ROW[1:]))
_NANS = {n: [math.nan] * n for n in _MEAS_N}
_USBL, _USBL_PING, _DVL, _DVL_LOCK = _span("usbl_x", "usbl_z"), COL["usbl_ping"], _span("dvl_u", "dvl_w"), COL["dvl_lock"]
_IMU, _HEADING, _PRESSURE, _NAV = _span("imu_p", "imu_fz"), _span("heading", "heading"), _span("pressure_z", "pressure_z"), _span("nav_x", "nav_nees")


@dataclass
class RunResult:
    scenario: dict
    log: np.ndarray                       # (rows, len(COLUMNS)) at the log rate
    metrics: dict
    diverged: str | None = None           # why the run stopped early, or None
    params: dict = field(default_factory=dict)
    interrupted: bool = False             # stopped by SIGINT / SIGTERM (KeyboardInterrupt)
    failed: str | None = None             # the exception that ended the run, or None
    traceback: str | None = None          # its traceback (written to traceback.txt)
    gains: dict = field(default_factory=dict)  # the controller's derived gains (gains.json)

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
    kw = {k: v for k, v in ctrl.items() if k not in ("kind", "design", "model", "estimator")}
    return AutopilotConfig(kind=ctrl["kind"], design=DesignChoices(**ctrl["design"]), **kw)


def nominal_model(sc: dict) -> NominalModel:
    """The controller's own model: the table with `controller.model` overrides, for the
    scenario's thruster kind and damping variant (what the vehicle is declared to be). The
    plant's `vehicle.params` are not read."""
    kind = sc["vehicle"]["thruster"]
    return NominalModel.from_params(load_params(sc["controller"]["model"], kind, sc["vehicle"]["damping"]), kind)


def fix_specs(sc: dict) -> dict | None:
    """The position and depth fixes as the scenario specifies them, (rate Hz, noise m), for the
    observer's design (the controller's knowledge of its sensors' data sheets, not their
    readings); for the realistic suite (its fixes come from the instruments' own models) the
    DVL's alone, "velocity": (rate Hz, noise floor m/s, noise per speed), for the current
    filter."""
    sen = sc["sensors"]
    if sen["suite"] != "ideal":
        d = sen["dvl"]
        return {"velocity": (d["rate"], d["noise"], d["noise_per_speed"])}
    return {k: (sen[k]["rate"], sen[k]["noise"]) for k in ("position", "depth")}


def make_autopilot(sc: dict, reference, rng, model: NominalModel | None = None) -> Autopilot:
    """model: the controller's own model if already built (nominal_model(sc))."""
    return Autopilot(nominal_model(sc) if model is None else model,
                     autopilot_config(sc["controller"]), reference, rng, fix_specs(sc))


class Simulation:
    """A scenario's world, sensors, actuators and log, advanced step by step.

    The order within a physics step k is fixed: `observe()` (sensors sample when due, the log
    row when due, divergence checks), then the controller may act on `readings()`, then
    `step(cmd)` (thruster limits, MuJoCo and the plugins). `run()` drives it with the
    scenario's own controller; the dm_control environment drives it with an agent's actions.
    """

    def __init__(self, sc: dict, progress=None, sink=None):
        self.sc, self.progress, self.sink = sc, progress, sink
        self.wall0 = time.perf_counter()
        self.dt = dt = sc["dt"]
        self.n_steps = int(round(sc["duration"] / dt))
        self.n_log = _ratio(sc["output"]["log_rate"], dt, "output.log_rate")
        ctrl = sc["controller"]
        self.closed_loop = ctrl["kind"] != "none"
        self.n_ctrl = _ratio(ctrl["rate"], dt, "controller.rate")
        ss = np.random.SeedSequence(sc["seed"])
        rng_current, rng_sensors, self.rng_control = (np.random.default_rng(s) for s in ss.spawn(3))

        veh_cfg = sc["vehicle"]
        self.vehicle = Vehicle(params=veh_cfg["params"], effects=veh_cfg["effects"],
                               added_mass=veh_cfg["added_mass"], thruster=veh_cfg["thruster"],
                               damping=veh_cfg["damping"])
        self.params = dict(self.vehicle.params)
        self.phys = phys = self.vehicle.physics(dt=dt)
        cur = sc["current"]
        phys.current = OceanCurrent(cur["kind"], mean=cur["mean"], sigma=cur["sigma"], mu=cur["mu"],
                                    limit=cur["limit"], rng=rng_current)
        ol = sc["open_loop"]
        phys.reset(sc["initial"]["eta"], sc["initial"]["nu"], fins=np.zeros(4) if self.closed_loop else ol["fins"])
        sen = sc["sensors"]
        realistic = sen["suite"] == "realistic"
        self.sensors = SensorSuite({name: ChannelSpec(**sen[name]) for name in CHANNELS}, rng_sensors,
                                   realistic=sen if realistic else None,
                                   water_depth=sc["environment"]["water_depth"], g=self.params["g"])
        self.nav = None                 # the navigation filter (realistic suite only)
        if realistic:
            from .navigation import Navigation
            self.nav = Navigation(sc, load_params(ctrl["model"], veh_cfg["thruster"], veh_cfg["damping"])["g"])
        self.reference = ReferencePath(sc["reference"]["points"], sc["reference"]["speed"])
        self.thruster = Thruster(phys, veh_cfg["thruster"])
        if not self.closed_loop:
            phys.body_wrench = [float(x) for x in ol["body_wrench"]]

        # the log grows by blocks as it is simulated (no allocation for the whole duration);
        # each full block also goes to `sink` (trajectory.csv as it is produced)
        self._blocks: list[np.ndarray] = []
        self._block = self._new_block()
        self._brow = self._sunk = 0      # rows in the block, of which already sunk
        rows = self.n_steps // self.n_log + 1
        self.log_stride = -(-rows // MAX_ROWS)
        self.stats = None
        if self.log_stride > 1:
            from .metrics import ErrorStats
            self.stats = ErrorStats(sc["output"]["settle_band"], self.log_stride)
        idx = phys.idx                  # gimbal yaw, pitch, then the four fins (the log's order)
        self._actuator_qpos = np.array([*idx.gimbal_qpos, *idx.fin_qpos], dtype=np.int64)
        # MuJoCo's bad-acceleration counter, a live view (d.warning[...] costs microseconds)
        self._bad_qacc = phys.data.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        # kept views and values for the log row (each d.<field> makes a new array, ~0.3 us)
        self._act, self._qpos, self._ctrl = phys.data.act, phys.data.qpos, phys.data.ctrl
        self._qvel, self._state = phys.data.qvel, np.empty(12)      # the state read-out: eta, nu
        self._i_thrust, self._max_speed = idx.act_thrust, sc["output"]["max_speed"]
        # the C stepping loop's state (step(); plugin.Steps), passed by reference
        self._c = c = plugin.Steps(m=phys.model._address, d=phys.data._address, dt=dt)
        c.adr[:] = (idx.act_thrust, *idx.act_gimbal, CURRENT.start)
        self._c_state = np.ctypeslib.as_array(c.s)
        self._c_ref = ctypes.byref(c)
        self._c_rows = None              # the current rows c.current points into (kept alive)
        self.row = 0
        self.k = 0
        self._observed = -1
        self._next_event = 0            # the next step at which a sensor or the log is due
        # what the controller last reported, for the log
        self.est = np.full(6, np.nan)
        self.xi, self.P, self.saturated = 1.0, 1.0, 0.0
        self.impulse = self.energy = self.on_time = 0.0
        self.n_ctrl_steps = self.n_sat = 0
        self.diverged = None
        self._next_progress = 0.0

    @property
    def t(self) -> float:
        return self.k * self.dt

    @property
    def finished(self) -> bool:
        return self.diverged is not None or self.k >= self.n_steps

    def readings(self) -> dict:
        return self.sensors.reading()

    def stamps(self) -> dict:
        return self.sensors.stamps()

    def controller_inputs(self) -> tuple[dict, dict, tuple | None]:
        """(readings, stamps, nav) for Autopilot.step: the ideal channels as they are, or the
        realistic ones and the navigation filter's estimate (navigation.py)."""
        if self.nav is None:
            return self.sensors.reading(), self.sensors.stamps(), None
        return self.nav.controller_inputs(self.t, self.sensors.reading(), self.sensors.stamps())

    def observe(self) -> None:
        """Sensors and log at the present step (once per step; a no-op when repeated)."""
        k = self.k
        if k < self._next_event or self._observed == k or self.diverged:
            return                      # most steps: nothing is due
        self._observed = k
        t = k * self.dt
        phys, sensors = self.phys, self.sensors
        logging = k % self.n_log == 0
        if logging or t + 1e-12 >= sensors.next_due:
            st = self._state            # (as phys.state_speed(), into a kept array)
            speed2 = marine_state(self._qpos, self._qvel, st)
            eta, nu = st[0:6], st[6:12]
            sensors.update(t, eta, nu)
            if self.nav is not None:
                self.nav.update(t, sensors)
        next_log = (k // self.n_log + 1) * self.n_log
        next_sensor = math.ceil((sensors.next_due - 1e-12) / self.dt)
        self._next_event = min(next_log, next_sensor)
        if not logging:
            return
        max_speed = self._max_speed
        if math.isnan(speed2):
            self.diverged = f"non-finite state at t = {t:.3f} s"
        elif speed2 > max_speed * max_speed:
            self.diverged = f"speed above output.max_speed = {max_speed} m/s at t = {t:.3f} s"
        elif self._bad_qacc.number:
            self.diverged = f"MuJoCo reported a bad acceleration (instability) before t = {t:.3f} s"
        if self.diverged:
            return
        # the row up to the ideal sensors' columns, as one list in one numpy call
        vals = [t, *st.tolist(), *self.est.tolist(), *self.reference.position(t).tolist(),
                self._act[0], *self._qpos[self._actuator_qpos].tolist(), self.xi, self.P, *phys.current.now,
                self._ctrl[self._i_thrust], self.saturated]
        for n, ch in zip(_MEAS_N, sensors.channels.values()):
            vals += _NANS[n] if ch.value is None else ch.value.tolist()
        row = self._block[self._brow]
        row[:_IDEAL_END] = vals
        if self.nav is not None:
            self._log_realistic(row, t, eta)
        self.row += 1
        self._brow += 1
        if self._brow == len(self._block):
            self._flush()
        if self.progress is not None and t >= self._next_progress:
            self.progress(t / self.sc["duration"])
            self._next_progress += self.sc["duration"] / 100

    def _log_realistic(self, row: np.ndarray, t: float, eta: np.ndarray) -> None:
        rs = self.sensors.realistic
        for span, ch in ((_USBL, rs.usbl), (_DVL, rs.dvl), (_IMU, rs.imu), (_HEADING, rs.heading),
                         (_PRESSURE, rs.pressure)):
            if ch.value is not None:
                row[span] = ch.value
        row[_USBL_PING] = np.nan if rs.usbl.ping is None else rs.usbl.ping
        row[_DVL_LOCK] = float(rs.dvl.lock)
        row[_NAV] = self.nav.log_values(t, eta)

    def report(self, out) -> None:
        """Record what a controller said this period (for the log and the metrics)."""
        self.xi, self.P, self.est = out.xi, out.P, out.estimate
        self.saturated = float(out.saturated)
        self.n_ctrl_steps += 1
        self.n_sat += out.saturated

    @property
    def next_event(self) -> int:
        """The next step at which observe() has work (a sensor sample or a log row is due)."""
        return max(self._next_event, self.k + 1)

    def step(self, cmd: ActuatorCommand, n: int = 1) -> None:
        """n physics steps under `cmd` (after observe(); n > 1 only while observe() has nothing
        due: run() asks for n = steps to the next event). The steps run in C
        (auv_mj/plugin/stepper.c: the gimbal slew, the thrust integrals, the current into the
        plugin's input, mj_step), operation for operation the Python loop of _step_python,
        which Python effects (VehiclePhysics.add_effect) still need."""
        if self.phys.python_effects:
            return self._step_python(cmd, n)
        thr, dt, s, c = self.thruster, self.dt, self._c_state, self._c
        if cmd is not thr.last:
            thr.command(cmd)
        sp, tg = thr.setpoint, thr.targets
        s[0:8] = (thr.rate * dt, sp[0], sp[1], tg[0], tg[1], self.impulse, self.energy, self.on_time)
        current, step_n, ref = self.phys.current, plugin.step_n, self._c_ref
        left = n
        while left:
            rows, k0, m = current.ahead(dt, left)
            if rows is not self._c_rows:
                self._c_rows, c.current, c.stride = rows, rows.ctypes.data, 3 if len(rows) > 1 else 0
            done = step_n(ref, m, k0)
            left -= done
            if done < m:                 # an mju_error inside MuJoCo (as the bindings raise it)
                break
        _, sp[0], sp[1], _, _, self.impulse, self.energy, self.on_time = s.tolist()
        thr.idle = sp == tg
        self.k += n - left
        if left:
            raise mujoco.FatalError(c.message.decode(errors="replace"))

    def _step_python(self, cmd: ActuatorCommand, n: int) -> None:
        """Simulation.step's loop in Python, a physics step at a time."""
        d, dt, i_thrust = self.phys.data, self.dt, self.phys.idx.act_thrust
        thr, phys_step, act, ctrl = self.thruster, self.phys.step, d.act, d.ctrl
        impulse, energy, on_time = self.impulse, self.energy, self.on_time
        on = ctrl[i_thrust] != 0.0      # the thrust command changes only in thr.apply
        for _ in range(n):
            if not (thr.idle and cmd is thr.last):
                thr.apply(cmd, dt)
                on = ctrl[i_thrust] != 0.0
            T = float(act[0])
            impulse += abs(T) * dt
            energy += T * T * dt
            if on:
                on_time += dt
            phys_step()
        self.impulse, self.energy, self.on_time = impulse, energy, on_time
        self.k += n

    def _new_block(self) -> np.ndarray:
        return np.full((min(CHUNK, self.n_steps // self.n_log + 1), len(COLUMNS)), np.nan)

    def _flush(self) -> None:
        """Hand the rows logged since the last flush to the sink; start a new block if full."""
        if self._brow > self._sunk:
            new = self._block[self._sunk:self._brow]
            if self.sink is not None:
                self.sink(new)
            if self.stats is not None:
                self.stats.add(new)
        self._sunk = self._brow
        if self._brow == len(self._block):
            self._blocks.append(self._kept() if self.log_stride > 1 else self._block)
            self._block, self._brow, self._sunk = self._new_block(), 0, 0

    def _kept(self) -> np.ndarray:
        """The rows of the current block kept in memory: every log_stride-th row of the run."""
        offset = -(self.row - self._brow) % self.log_stride
        return self._block[offset:self._brow:self.log_stride].copy()

    @property
    def log(self) -> np.ndarray:
        """The rows logged so far (a copy when they span several blocks); every log_stride-th
        row only, for a run longer than MAX_ROWS rows."""
        parts = self._blocks + [self._kept() if self.log_stride > 1 else self._block[:self._brow]]
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def result(self, interrupted: bool = False, failed: str | None = None, tb: str | None = None) -> RunResult:
        self._flush()
        log = self.log
        wall = time.perf_counter() - self.wall0
        sim_time = float(log[-1, 0]) if self.row else 0.0
        if self.stats is not None:               # (the log kept only every n-th row)
            sim_time = self.stats.t_last or 0.0
        from .metrics import run_metrics
        metrics = run_metrics(log, self.sc, thrust_impulse=self.impulse, thrust_energy=self.energy,
                              on_time=self.on_time,
                              saturation_fraction=(self.n_sat / self.n_ctrl_steps if self.n_ctrl_steps else 0.0),
                              wall_time=wall, sim_time=sim_time, stepped_time=self.k * self.dt,
                              complete=not (self.diverged or interrupted or failed), stats=self.stats)
        if self.nav is not None:                 # the navigation filter's error and consistency
            from .navigation import log_metrics
            f = self.nav.filter
            metrics.update(log_metrics(log), nav_fixes_used=f.n_fixes, nav_fixes_rejected=f.n_rejected,
                           nav_relocks=f.n_relocks)
        if self.log_stride > 1:
            metrics["log_rows_kept_every"] = self.log_stride    # in the recording and figures
        metrics["diverged"] = self.diverged
        metrics["interrupted"] = bool(interrupted)
        metrics["failed"] = failed
        metrics["auv_mj_build"] = build_id()
        metrics["auv_mj_version"] = __version__
        return RunResult(self.sc, log, metrics, self.diverged, self.params, interrupted, failed, tb)


def open_loop_command(sc: dict) -> ActuatorCommand:
    ol = sc["open_loop"]
    return ActuatorCommand(ol["thrust"], ol["gimbal"][0], ol["gimbal"][1], tuple(ol["fins"]))


def run(sc: dict, progress=None, sink=None) -> RunResult:
    """Simulate a resolved scenario with its own controller. `progress(fraction)` is called
    now and then if given; `sink(rows)` receives the log as it is produced (streaming.py).

    The run always returns what was simulated: a KeyboardInterrupt (SIGINT, or SIGTERM through
    the CLI) ends it with `interrupted`, a floating-point error (a value beyond the float
    range, typically absurd input) as a divergence, any other exception with `failed`."""
    sim = Simulation(sc, progress, sink)
    if sim.closed_loop:
        pilot = make_autopilot(sc, sim.reference, sim.rng_control)
        cmd = ActuatorCommand()
    else:
        pilot, cmd = None, open_loop_command(sc)
    n_ctrl = sim.n_ctrl if pilot is not None else sim.n_steps
    try:
        while True:
            sim.observe()
            if sim.finished:
                break
            k = sim.k
            if pilot is not None and k % n_ctrl == 0:
                readings, stamps, nav = sim.controller_inputs()
                out = pilot.step(sim.t, readings, stamps, nav=nav)
                if out is not None:
                    cmd = out.command
                    sim.report(out)
                else:                             # no position yet: attitude only
                    held = pilot.hold(sim.t, readings)
                    if held is not None:
                        cmd = held
            # up to the next sensor sample, log row, control period or the end: nothing else is due
            sim.step(cmd, min(sim.next_event, (k // n_ctrl + 1) * n_ctrl, sim.n_steps) - k)
    except BaseException as exc:         # noqa: BLE001 - whatever stops the run, keep what it made
        result = _stopped(sim, exc)
    else:
        result = sim.result()
    if pilot is not None:
        result.gains = pilot.design_record()
    return result
def _stopped(sim: Simulation, exc: BaseException) -> RunResult:
    """The result of a run that an exception ended at step sim.k (see run())."""
    import traceback
    where = f"at t = {sim.t:.3f} s"
    if isinstance(exc, KeyboardInterrupt):
        return sim.result(interrupted=True)
    if isinstance(exc, ArithmeticError):
        sim.diverged = f"{type(exc).__name__} {where} ({exc}): a value left the floating-point range"
        return sim.result()
    if not isinstance(exc, Exception):   # SystemExit, GeneratorExit: not ours to swallow
        raise exc
    return sim.result(failed=f"{type(exc).__name__} {where}: {exc}", tb="".join(traceback.format_exception(exc)))
