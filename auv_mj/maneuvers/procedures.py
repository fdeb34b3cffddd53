"""The manoeuvres: the open-loop vehicle driven through each standard procedure.

Each procedure starts from a trimmed straight run at the given speed and depth (body velocity
[U, 0, 0, 0, 0, 0], the thrust that balances the axial drag at U, fins at zero: an exact
equilibrium of the model) and commands the rudders as the procedure prescribes, with the
thruster axial (gimbal at zero) at a constant setting. Only the stern planes hold depth (the
vehicle is open-loop unstable in pitch; a submerged turning circle is run at constant depth), and
only the reverse spiral and the depth step close a loop on the rudder or the depth reference,
because those procedures are defined that way.

Rudder sense at this interface: `rudder` > 0 turns the vehicle to starboard (heading
increases). On the vehicle that is delta_r = -rudder on both rudders (models/README.md: +delta_r
turns to port).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from ..errors import BadInput, Diverged
from . import ittc

NAMES = ("turning_circle", "zigzag", "pullout", "spiral", "depth_step", "speed_trial")

# results.json: exactly these keys (scripts rely on them); None where a manoeuvre does not measure one
RESULT_KEYS = ("advance_m", "transfer_m", "tactical_diameter_m", "steady_turning_diameter_m",
               "speed_loss_fraction", "drift_angle_deg", "first_overshoot_deg",
               "second_overshoot_deg", "first_overshoot_time_s", "residual_yaw_rate_deg_s",
               "loop_width_deg", "rise_time_s", "overshoot_m", "speed_m_s", "rudder_deg",
               "thrust_N")


@dataclass
class Settings:
    """Procedure settings; every field can be set with --set NAME=VALUE (units in the name)."""

    dt: float = 0.002                  # physics step, s
    depth: float = 10.0                # depth of the run, m
    approach_s: float = 5.0            # straight trimmed run before the execute, s
    sample_s: float = 0.05             # recording interval, s
    control_s: float = 0.02            # autopilot period (depth hold, reverse-spiral rate loop), s
    max_time_s: float = 400.0          # an open-ended part (turn until a heading) stops after, s
    turn_deg: float = 760.0            # turning circle: heading change to run to
    zigzag_executes: int = 5           # zig-zag: counter-rudder executes to run
    pullout_turn_deg: float = 360.0    # pull-out: steady turn before the rudder returns to zero
    pullout_s: float = 40.0            # pull-out: run after the rudder returned to zero, s
    spiral_steps: int = 5              # spiral: rudder angles per side of zero (sweep resolution)
    spiral_hold_s: float = 20.0        # spiral: time held at each rudder angle, s
    spiral_window_s: float = 6.0       # spiral: steady yaw rate = mean over the last window, s
    reverse_spiral: str = "auto"       # auto (only where the direct spiral shows a loop), on, off
    reverse_kp: float = 4.0            # reverse spiral: rudder per yaw-rate error, rad/(rad/s)
    reverse_ki: float = 2.0            # reverse spiral: integral gain, rad/(rad)
    depth_step_m: float = 2.0          # depth step: size (positive: deeper), m
    depth_step_s: float = 60.0         # depth step: run after the step, s
    speed_levels: int = 6              # speed trial: thrust settings, speeds U/2 .. U (--speed)
    speed_hold_s: float = 40.0         # speed trial: time at each thrust setting, s
    pitch_max_deg: float = 15.0        # depth hold: largest commanded pitch, deg
    depth_tau_s: float = 4.0           # depth hold: outer loop time constant (pitch = -dz/(U tau))
    k_theta: float = 2.0               # depth hold: planes per pitch error at 1.5 m/s, rad/rad
    k_q: float = 1.5                   # depth hold: planes per pitch rate at 1.5 m/s, rad/(rad/s)
    params: dict = field(default_factory=dict)   # vehicle parameter overrides (--set params.NAME=V)
    damping: str = "estimated"         # the vehicle's damping variant (--damping)

    @classmethod
    def from_overrides(cls, items) -> "Settings":
        """Settings from KEY=VALUE strings; unknown keys and bad values raise BadInput."""
        s = cls()
        known = {f.name: f for f in fields(cls) if f.name not in ("params", "damping")}
        for item in items:
            if "=" not in item:
                raise BadInput(f"--set {item!r}: expected KEY=VALUE")
            key, val = (p.strip() for p in item.split("=", 1))
            if key.startswith("params."):
                try:
                    s.params[key[7:]] = float(val)
                except ValueError:
                    raise BadInput(f"--set {key}: {val!r} is not a number") from None
                continue
            if key not in known:
                raise BadInput(f"--set {key}: unknown key (known: {', '.join(sorted(known))}, "
                               "params.<vehicle parameter>)")
            typ = known[key].type
            try:
                if typ == "str":
                    if val not in ("auto", "on", "off"):
                        raise ValueError
                    setattr(s, key, val)
                elif typ == "int":
                    setattr(s, key, int(val))
                else:
                    setattr(s, key, float(val))
            except ValueError:
                raise BadInput(f"--set {key}: bad value {val!r} (expected {typ}"
                               + (": auto, on or off" if typ == "str" else "") + ")") from None
            if typ != "str" and not getattr(s, key) > 0:
                raise BadInput(f"--set {key}: must be positive, got {val}")
        return s


@dataclass
class Record:
    """A sampled run. t (N,) s; eta (N, 6) with psi unwrapped; nu (N, 6); rudder (N,) the
    rudder angle in turning sense (deg, > 0 turns to starboard) as the fin actually stands;
    rudder_cmd (N,) the command (deg); plane (N,) the stern-plane angle (deg); thrust (N,) N;
    z_ref (N,) the depth reference, m."""

    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    rudder: np.ndarray
    rudder_cmd: np.ndarray
    plane: np.ndarray
    thrust: np.ndarray
    z_ref: np.ndarray

    @property
    def psi(self):
        return self.eta[:, 5]


def trim_thrust(params, speed: float) -> float:
    """Axial thrust balancing the axial drag of the straight run at `speed` (X_u U + X_uu U|U|)."""
    return -(params["X_u"] * speed + params["X_uu"] * speed * abs(speed))


def check_inputs(vehicle, speed: float, rudder_deg: float | None = None) -> None:
    """Reject a speed the thruster cannot hold or a rudder angle beyond the fin limit (BadInput)."""
    p = vehicle.params
    if not (math.isfinite(speed) and speed > 0):
        raise BadInput(f"--speed: must be a positive number of m/s, got {speed}")
    need = trim_thrust(p, speed)
    if need > p["thrust_max"]:
        u_max = _max_speed(p)
        raise BadInput(f"--speed {speed:g} m/s: the straight run needs {need:.1f} N of thrust, more "
                       f"than thrust_max = {p['thrust_max']:g} N (the thruster reaches at most "
                       f"{u_max:.2f} m/s)")
    if rudder_deg is not None:
        lim = math.degrees(p["fin_max"])
        if not math.isfinite(rudder_deg) or abs(rudder_deg) > lim + 1e-9:
            raise BadInput(f"--angle {rudder_deg:g} deg: beyond the fin limit fin_max = {lim:.2f} deg")


def _max_speed(p) -> float:
    a, b = -p["X_uu"], -p["X_u"]
    T = p["thrust_max"]
    return (-b + math.sqrt(b * b + 4 * a * T)) / (2 * a) if a > 0 else T / b


class Runner:
    """One open-loop vehicle on a trimmed straight run, driven by rudder laws, depth held by the
    stern planes, thrust constant unless changed."""

    def __init__(self, vehicle, speed: float, s: Settings):
        self.s = s
        self.U = speed
        self.phys = phys = vehicle.physics(s.dt)
        p = phys.params
        phys.reset([0, 0, s.depth, 0, 0, 0], [speed, 0, 0, 0, 0, 0], fins=np.zeros(4))
        self.fin_max = p["fin_max"]
        self._act = int(phys.model.actuator_actadr[phys.idx.act_thrust])
        self.set_thrust(trim_thrust(p, speed), settled=True)
        self.z_ref = s.depth
        self.rudder_cmd = 0.0                 # turning sense, rad
        self._rows: list[np.ndarray] = []
        self._n_ctrl = max(1, int(round(s.control_s / s.dt)))
        self._n_sample = max(1, int(round(s.sample_s / s.dt)))
        self._k = 0
        self.psi_unwrapped = 0.0
        self.psi_ref = 0.0                    # for hold_heading
        self._psi_last = 0.0
        self._kth, self._kq = s.k_theta, s.k_q
        self._theta_max = math.radians(s.pitch_max_deg)
        self._plane = 0.0
        self._record()

    def set_thrust(self, T: float, settled: bool = False) -> None:
        p = self.phys.params
        self.thrust_cmd = min(p["thrust_max"], max(p["thrust_min"], T))
        self.phys.data.ctrl[self.phys.idx.act_thrust] = self.thrust_cmd
        if settled:                            # the lag state too: the trimmed run is steady
            self.phys.data.act[self._act] = self.thrust_cmd

    @property
    def t(self) -> float:
        return self.phys.time

    def _planes(self, eta, nu) -> float:
        """Depth hold: pitch command from the depth error, planes from the pitch error and rate."""
        th = eta[4]
        u = max(0.3, nu[0])
        scale = min(25.0, (1.5 / u) ** 2)       # fin authority goes as u^2
        theta_d = (eta[2] - self.z_ref) / (u * self.s.depth_tau_s)
        theta_d = max(-self._theta_max, min(self._theta_max, theta_d))
        return scale * (self._kth * (th - theta_d) + self._kq * nu[4])

    def _apply(self, eta, nu) -> None:
        r = max(-self.fin_max, min(self.fin_max, self.rudder_cmd))
        self.rudder_cmd = r
        self._plane = max(-self.fin_max, min(self.fin_max, self._planes(eta, nu)))
        self.phys.set_fins([-r, -r, self._plane, self._plane])

    def _record(self) -> None:
        eta, nu = self.phys.state()
        q = self.phys.data.qpos
        fin = self.phys.idx.fin_qpos
        self._rows.append(np.concatenate([[self.t], eta, nu, [
            -q[fin[0]], self.rudder_cmd, q[fin[2]], float(self.phys.data.act[self._act]),
            self.z_ref]]))

    def run(self, duration: float, law=None, stop=None) -> None:
        """Advance `duration` seconds (or until stop(runner, eta, nu) is true). `law(runner, eta,
        nu)` may set runner.rudder_cmd each control period."""
        n = int(round(duration / self.s.dt))
        phys = self.phys
        eta, nu = phys.state()
        self._apply(eta, nu)
        for _ in range(n):
            phys.step()
            self._k += 1
            if self._k % self._n_ctrl == 0 or self._k % self._n_sample == 0:
                eta, nu, sp2 = phys.state_speed()
                if not sp2 < 2500.0:
                    self._record()
                    raise Diverged(f"the simulation diverged at t = {self.t:.2f} s")
                d = (eta[5] - self._psi_last + math.pi) % (2 * math.pi) - math.pi
                self.psi_unwrapped += d
                self._psi_last = eta[5]
                if self._k % self._n_sample == 0:
                    self._record()
                if self._k % self._n_ctrl == 0:
                    if stop is not None and stop(self, eta, nu):
                        break
                    if law is not None:
                        law(self, eta, nu)
                    self._apply(eta, nu)

    def tail(self, seconds: float, column: str) -> np.ndarray:
        """The last `seconds` of one recorded column: 't', 'r' (deg/s), 'U' (m/s), 'rudder'."""
        n = max(2, int(round(seconds / self.s.sample_s)) + 1)
        a = np.array(self._rows[-n:])
        if column == "t":
            return a[:, 0]
        if column == "r":
            return np.degrees(a[:, 12])
        if column == "U":
            return np.hypot(a[:, 7], a[:, 8])
        return np.degrees(a[:, 13])

    def record(self) -> Record:
        a = np.array(self._rows)
        eta = a[:, 1:7].copy()
        eta[:, 5] = np.unwrap(eta[:, 5])
        return Record(a[:, 0], eta, a[:, 7:13], np.degrees(a[:, 13]), np.degrees(a[:, 14]),
                      np.degrees(a[:, 15]), a[:, 16], a[:, 17])


def hold_heading(rn, eta, nu) -> None:
    """Heading hold on the rudders (for the procedures that need a straight run: the speed trial
    and the depth step): the same structure and gains as the depth hold's pitch loop."""
    u = max(0.3, nu[0])
    scale = min(25.0, (1.5 / u) ** 2)
    rn.rudder_cmd = scale * (rn.s.k_theta * (rn.psi_ref - rn.psi_unwrapped) - rn.s.k_q * nu[5])


def _results(**kw) -> dict:
    out = {k: None for k in RESULT_KEYS}
    for k, v in kw.items():
        if k not in out:
            raise KeyError(k)
        out[k] = None if v is None else float(v)
    return out


@dataclass
class Outcome:
    """One manoeuvre: its name and variant label, the results (RESULT_KEYS), extra results for
    the report, and the runs it made (label -> Record)."""

    name: str
    label: str
    results: dict
    extra: dict
    runs: dict
    speed: float
    angle: float | None


# --- the procedures --------------------------------------------------------------------------

def turning_circle(vehicle, speed: float, rudder_deg: float, s: Settings) -> Outcome:
    """Rudder put over to `rudder_deg` (> 0: starboard turn) after the approach and held until the
    heading has changed by `turn_deg`."""
    check_inputs(vehicle, speed, rudder_deg)
    run = Runner(vehicle, speed, s)
    run.run(s.approach_s)
    t_ex = run.t
    run.rudder_cmd = math.radians(rudder_deg)
    run.run(s.max_time_s, stop=lambda rn, e, n: abs(rn.psi_unwrapped) >= math.radians(s.turn_deg))
    rec = run.record()
    turn = ittc.turning_circle(rec.t, rec.eta[:, 0], rec.eta[:, 1], rec.psi, rec.nu[:, 0],
                               rec.nu[:, 1], t_ex)
    res = _results(advance_m=turn.advance_m, transfer_m=turn.transfer_m,
                   tactical_diameter_m=turn.tactical_diameter_m,
                   steady_turning_diameter_m=turn.steady_turning_diameter_m,
                   speed_loss_fraction=turn.speed_loss_fraction,
                   drift_angle_deg=turn.drift_angle_deg, speed_m_s=speed, rudder_deg=rudder_deg,
                   thrust_N=run.thrust_cmd)
    extra = {"t_execute_s": t_ex, "steady_yaw_rate_deg_s": turn.steady_yaw_rate_deg_s,
             "steady_speed_m_s": turn.steady_speed_m_s,
             "steady_roll_deg": float(np.degrees(rec.eta[-20:, 3].mean())),
             "diameter_over_length": (None if turn.steady_turning_diameter_m is None else
                                      turn.steady_turning_diameter_m / vehicle.params["L"])}
    return Outcome("turning_circle", f"turning_circle_{rudder_deg:g}", res, extra, {"turn": rec},
                   speed, rudder_deg)


def zigzag(vehicle, speed: float, rudder_deg: float, switch_deg: float, s: Settings) -> Outcome:
    """Zig-zag rudder_deg/switch_deg: rudder to starboard (to port first if rudder_deg < 0); at
    each heading change of +-switch_deg the rudder is reversed; `zigzag_executes` counter-rudder
    executes."""
    check_inputs(vehicle, speed, rudder_deg)
    if not (math.isfinite(switch_deg) and switch_deg > 0):
        raise BadInput(f"--angle: the heading switch must be positive, got {switch_deg}")
    a, b = math.radians(abs(rudder_deg)), math.radians(switch_deg)
    run = Runner(vehicle, speed, s)
    run.run(s.approach_s)
    t_ex = run.t
    psi0 = run.psi_unwrapped
    run.rudder_cmd = math.copysign(a, rudder_deg)
    count = [0]

    def law(rn, eta, nu):
        d = rn.psi_unwrapped - psi0
        if count[0] >= s.zigzag_executes:
            return                           # the last counter-rudder is held
        if rn.rudder_cmd > 0 and d >= b or rn.rudder_cmd < 0 and d <= -b:
            rn.rudder_cmd = -rn.rudder_cmd
            count[0] += 1

    state = {"end": None, "unchecked": False}

    def stop(rn, eta, nu):
        # a counter-rudder that cannot check the yaw lets the vehicle turn on: stop at half a turn
        if abs(rn.psi_unwrapped - psi0) > math.radians(max(180.0, 4 * switch_deg)):
            state["unchecked"] = True
            return True
        # after the last execute, run until the heading has checked (the yaw rate has turned to
        # the counter-rudder's sense), plus 2 s
        if count[0] >= s.zigzag_executes and state["end"] is None and nu[5] * rn.rudder_cmd > 0:
            state["end"] = rn.t + 2.0
        return state["end"] is not None and rn.t >= state["end"]

    run.run(s.max_time_s, law=law, stop=stop)
    rec = run.record()
    z = ittc.zigzag(rec.t, rec.psi, rec.rudder_cmd, t_ex, switch_deg)
    res = _results(first_overshoot_deg=z.first_overshoot_deg,
                   second_overshoot_deg=z.second_overshoot_deg,
                   first_overshoot_time_s=z.first_overshoot_time_s, speed_m_s=speed,
                   rudder_deg=abs(rudder_deg), thrust_N=run.thrust_cmd)
    extra = {"switch_deg": switch_deg, "second_overshoot_time_s": z.second_overshoot_time_s,
             "initial_turning_time_s": z.initial_turning_time_s, "period_s": z.period_s,
             "t_execute_s": t_ex, "executes": count[0], "yaw_checked": not state["unchecked"]}
    side = "" if rudder_deg > 0 else "_port_first"
    return Outcome("zigzag", f"zigzag_{abs(rudder_deg):g}_{switch_deg:g}{side}", res, extra,
                   {"zigzag": rec}, speed, rudder_deg)


def pullout(vehicle, speed: float, rudder_deg: float, s: Settings) -> Outcome:
    """Pull-out (Bech): a steady turn at +-rudder_deg, then the rudder to zero; the yaw rate it
    settles to is the residual rate (zero for a directionally stable vehicle). Run to both sides;
    the result is the mean magnitude of the two."""
    check_inputs(vehicle, speed, rudder_deg)
    runs, extra, res_side = {}, {}, []
    for side, sgn in (("starboard", 1.0), ("port", -1.0)):
        run = Runner(vehicle, speed, s)
        run.run(s.approach_s)
        run.rudder_cmd = sgn * math.radians(abs(rudder_deg))
        run.run(s.max_time_s,
                stop=lambda rn, e, n: abs(rn.psi_unwrapped) >= math.radians(s.pullout_turn_deg))
        t_zero = run.t
        r_turn = float(np.degrees(run.phys.state()[1][5]))
        run.rudder_cmd = 0.0
        run.run(s.pullout_s)
        rec = run.record()
        runs[side] = rec
        r_res = ittc.residual_yaw_rate(rec.t, rec.nu[:, 5], rec.t[-1] - 10.0)
        res_side.append(abs(r_res))
        extra[f"{side}_turn_yaw_rate_deg_s"] = r_turn
        extra[f"{side}_residual_yaw_rate_deg_s"] = r_res
        extra[f"{side}_t_rudder_zero_s"] = t_zero
    res = _results(residual_yaw_rate_deg_s=float(np.mean(res_side)), speed_m_s=speed,
                   rudder_deg=abs(rudder_deg), thrust_N=trim_thrust(vehicle.params, speed))
    return Outcome("pullout", f"pullout_{abs(rudder_deg):g}", res, extra, runs, speed, rudder_deg)


def spiral(vehicle, speed: float, rudder_deg: float, s: Settings) -> Outcome:
    """Direct spiral (Dieudonne): from a steady turn at +rudder_deg the rudder is stepped down to
    -rudder_deg and back up, held `spiral_hold_s` at each angle; the steady yaw rate at each angle
    gives the r-delta curve, whose hysteresis loop width measures the instability. Where there
    is a loop (or with reverse_spiral = on), the reverse spiral (Bech) follows: a yaw-rate loop on
    the rudder holds each commanded rate and the mean rudder it needs is recorded, which traces
    the unstable branch inside the loop."""
    check_inputs(vehicle, speed, rudder_deg)
    amax = abs(rudder_deg)
    n = s.spiral_steps
    levels = np.linspace(amax, -amax, 2 * n + 1)
    sweep = np.concatenate([levels, levels[::-1][1:]])
    run = Runner(vehicle, speed, s)
    run.run(s.approach_s)
    rates, ts = [], []
    for k, a in enumerate(sweep):
        run.rudder_cmd = math.radians(a)
        run.run(2 * s.spiral_hold_s if k == 0 else s.spiral_hold_s)   # first: settle the turn
        r_mean, _ = ittc.steady_value(run.tail(s.spiral_window_s, "t"),
                                      run.tail(s.spiral_window_s, "r"), s.spiral_window_s)
        rates.append(r_mean)
        ts.append(run.t)
    rec = run.record()
    nd = len(levels)
    d_down, r_down = sweep[:nd], np.array(rates[:nd])
    d_up, r_up = sweep[nd - 1:], np.array(rates[nd - 1:])
    width = ittc.spiral_loop_width(d_down, r_down, d_up, r_up)
    runs = {"direct": rec}
    extra = {"direct_rudder_deg": sweep.tolist(), "direct_yaw_rate_deg_s": rates,
             "down_crossing_deg": ittc.zero_crossing(d_down, r_down),
             "up_crossing_deg": ittc.zero_crossing(d_up, r_up)}
    do_rev = s.reverse_spiral == "on" or (s.reverse_spiral == "auto" and width > 1e-6)
    if do_rev:
        # from the straight run outwards, one run per side: from inside a locked turn the rate
        # loop could not come back (the rudder saturates), so the sweep starts where it can hold
        r_max = max(abs(r_down).max(), abs(r_up).max())
        d_rev, r_rev, r_cmd_all = [], [], []
        for side in (1.0, -1.0):
            rev = Runner(vehicle, speed, s)
            rev.run(s.approach_s)
            integ = [0.0]
            target = [0.0]

            def law(rn, eta, nu):
                e = math.radians(target[0]) - nu[5]
                integ[0] += e * s.control_s
                cmd = s.reverse_kp * e + s.reverse_ki * integ[0]
                if abs(cmd) > rn.fin_max:          # anti-windup: hold the integral at the limit
                    integ[0] -= e * s.control_s
                rn.rudder_cmd = cmd

            for rc in side * np.linspace(0.0, r_max, n + 1):
                target[0] = rc
                rev.run(s.spiral_hold_s, law=law)
                w = s.spiral_window_s
                d_mean, _ = ittc.steady_value(rev.tail(w, "t"), rev.tail(w, "rudder"), w)
                r_mean, _ = ittc.steady_value(rev.tail(w, "t"), rev.tail(w, "r"), w)
                d_rev.append(d_mean)
                r_rev.append(r_mean)
                r_cmd_all.append(float(rc))
            runs["reverse_" + ("starboard" if side > 0 else "port")] = rev.record()
        order = np.argsort(r_cmd_all)
        extra.update(reverse_rudder_deg=[d_rev[k] for k in order],
                     reverse_yaw_rate_deg_s=[r_rev[k] for k in order],
                     reverse_commanded_deg_s=[r_cmd_all[k] for k in order])
    res = _results(loop_width_deg=width, speed_m_s=speed, rudder_deg=amax,
                   thrust_N=trim_thrust(vehicle.params, speed))
    return Outcome("spiral", f"spiral_{amax:g}", res, extra, runs, speed, rudder_deg)


def depth_step(vehicle, speed: float, s: Settings) -> Outcome:
    """Depth step: the depth-hold autopilot's reference steps by depth_step_m after the approach;
    rise time (10-90 %) and overshoot of the depth. This measures the vehicle with this
    autopilot (gains in Settings), as any depth-change trial does."""
    check_inputs(vehicle, speed)
    run = Runner(vehicle, speed, s)
    run.run(s.approach_s)
    t_step = run.t
    z0 = s.depth
    run.z_ref = z0 + s.depth_step_m
    run.run(s.depth_step_s, law=hold_heading)
    rec = run.record()
    st = ittc.step_response(rec.t, rec.eta[:, 2], t_step, z0, z0 + s.depth_step_m)
    res = _results(rise_time_s=st.rise_time_s, overshoot_m=st.overshoot_m, speed_m_s=speed,
                   thrust_N=run.thrust_cmd)
    extra = {"t_step_s": t_step, "step_m": s.depth_step_m, "settling_time_s": st.settling_time_s,
             "max_plane_deg": float(np.abs(rec.plane).max()),
             "max_pitch_deg": float(np.degrees(np.abs(rec.eta[:, 4]).max()))}
    return Outcome("depth_step", f"depth_step_{s.depth_step_m:g}", res, extra, {"step": rec},
                   speed, None)


def speed_trial(vehicle, speed: float, s: Settings) -> Outcome:
    """Speed trial: `speed_levels` constant thrust settings, from the one the table's drag says
    trims the vehicle at speed/2 up to the one for `speed` (evenly spaced in the square root of
    thrust), each held `speed_hold_s` from the previous steady state; the steady speed measured
    at each against its thrust. Depth held by the planes."""
    check_inputs(vehicle, speed)
    T_top = trim_thrust(vehicle.params, speed)
    frac = np.linspace(0.5, 1.0, s.speed_levels) if s.speed_levels > 1 else np.ones(1)
    levels = T_top * frac ** 2
    run = Runner(vehicle, speed * frac[0], s)      # start near the first speed
    speeds, drifts = [], []
    for T in levels:
        run.set_thrust(T)
        run.run(s.speed_hold_s, law=hold_heading)
        m, d = ittc.steady_value(run.tail(5.0, "t"), run.tail(5.0, "U"), 5.0)
        speeds.append(m)
        drifts.append(d)
    rec = run.record()
    res = _results(speed_m_s=speeds[-1], thrust_N=float(levels[-1]))
    # the axial drag coefficient the curve implies, T = -X_uu U^2 (least squares through 0)
    Us = np.array(speeds)
    xuu = -float((levels * Us ** 2).sum() / (Us ** 4).sum())
    extra = {"thrust_N": levels.tolist(), "steady_speed_m_s": speeds,
             "speed_drift_m_s": drifts, "fitted_X_uu": xuu, "table_X_uu": vehicle.params["X_uu"]}
    return Outcome("speed_trial", f"speed_trial_{speed:g}", res, extra, {"trial": rec}, speed, None)
