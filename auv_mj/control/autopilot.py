"""The paper's method on the vehicle (NOTES.md, "From the example to the vehicle").

Per earth axis (x, y, z; NED) the plant of eq. (5) is l1 = position error, l2 = its rate (not
measured), u = commanded acceleration. Each control period:

1. one high-gain observer per axis (eq. 12) updates (l1^, l2^) from the measured position error
   and the acceleration the thruster actually applied over the last period (so saturation and
   gating do not wind the estimate up), plus the persistent hydrodynamic force it balances
   (below) and, with way on, less the hull's axial drag at the estimated surge; at a corner of
   the reference path l2^ steps with v_ref;
2. the control law gives u per axis: backstepping (eq. 26/32), gated by the probability gain
   (eqs. 29-31; one Bernoulli xi for the one thruster), or the PID baseline;
3. the acceleration becomes an earth-frame force through the nominal inertia including added
   mass, M_e = R diag(m - X_udot, m - Y_vdot, m - Z_wdot) R^T, plus the feed-forward of the
   known net buoyancy;
4. the force is allocated to thrust, gimbal and fins (allocation.py).

The hydrodynamic force in the observer's input. The plant's l2' is the applied acceleration plus
the hydrodynamic force over the inertia: current drag, the drag and cross-flow drag the crab makes
(downstream), hull lift. Left out, a persistent force d biases the estimate (by d / (H^2 K2) in
l1^ and K1 d / (H K2) in l2^), and the law answers it only with an effective stiffness about 5x
lower than its own: in station keeping 0.3 N downstream held the vehicle 0.2 m downstream.
Without a flow sensor the persistent part is known from the force balance: on average the vehicle
does not accelerate, so the hydrodynamic force is minus the applied force's slow mean
(low-pass `disturbance_tau`). The observer is told the applied force plus that estimate. A full
hull model (drag and lift from an estimated flow) was tried instead and is unstable: the flow
speed it needs comes from the same force balance and feeds back on itself.

With K0 = 0 and xi = 0 the thruster is off: thrust exactly 0. The fins stay active (they cost
next to no energy and are not the actuator the paper gates).
The autopilot sees only sensor readings (sensors.py): it never touches the true state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .allocation import ActuatorCommand, AllocationGains, VectoredThrustAllocation
from .backstepping import Backstepping
from .observer import HighGainObserver
from .pid import PID
from .probability_gain import ConstantP, PiecewiseLinearP, ProbabilityGain, RandomUniformP
from .synthesis import synthesise

KINDS = ("probability_gain", "backstepping", "pid")


def _f(default, doc: str, unit: str = "", factory=None, **schema):
    """A dataclass field with its scenario documentation (read by the scenario schema; `schema`
    adds keys such as kind, length, min, max, choices)."""
    meta = {"doc": doc, "unit": unit, **schema}
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    return field(default=default, metadata=meta)


@dataclass
class AutopilotConfig:
    kind: str = _f("probability_gain", "control law: probability_gain, backstepping (xi = 1) "
                   "or pid")
    rate: float = _f(20.0, "control rate (control period 1/rate)", "Hz")
    H: float = _f(0.07, "high-gain parameter of observer and law (eq. 12, 26)", "1")
    K1: float = _f(20.0, "observer shape: poles H * roots(s^2 + K1 s + K2)", "1")
    K2: float = _f(100.0, "observer shape: poles H * roots(s^2 + K1 s + K2)", "1")
    Cf: float = _f(0.1, "growth bound of f for the synthesis of b1, b2 (eq. 11)", "1")
    Cg: float = _f(0.1, "growth bound of g for the synthesis of b1, b2 (eq. 11)", "1")
    beta: float = _f(1.0, "1: eq. 26; >= 2: inverse-optimal law of eq. 32", "1")
    K0: float = _f(0.0, "probability gain u = (K0 + xi Ku) u_bs: constant part", "1")
    Ku: float = _f(1.0, "probability gain u = (K0 + xi Ku) u_bs: gated part", "1")
    P: float = _f(0.7, "Prob{xi = 1} (constant; used unless P_schedule or P_range is set)", "1")
    P_schedule: list = _f(None, "[[t, P], ...]: P(t) piecewise linear (empty: constant P)",
                          "s, 1", factory=list, kind="rows", length=2)
    P_range: list = _f(None, "[P1, P2]: P drawn uniformly per control period (empty: constant P)",
                       "1", factory=list)
    pid_kp: float = _f(0.15, "PID proportional gain (acceleration per m of error)", "1/s^2")
    pid_ki: float = _f(0.005, "PID integral gain", "1/s^3")
    pid_kd: float = _f(1.0, "PID derivative gain (on the filtered measurement)", "1/s")
    pid_tau: float = _f(2.0, "PID derivative filter time constant", "s", min=0.0)
    disturbance_tau: float = _f(30.0, "low-pass time constant of the applied force whose mean the "
                                "observer takes as the hydrodynamic force it balances (0: off)",
                                "s", min=0.0)
    accel_max: float = _f(0.2, "limit of the commanded acceleration per earth axis", "m/s^2")
    allocation: AllocationGains = _f(None, "thrust/gimbal/fin allocation ([controller.allocation])",
                                     factory=AllocationGains)


@dataclass
class ControlOutput:
    command: ActuatorCommand
    xi: float
    P: float
    estimate: np.ndarray               # (6,) x^, y^, z^, vx^, vy^, vz^ (NED)
    accel_cmd: np.ndarray              # (3,) m/s^2
    saturated: bool


def _rotation(phi: float, theta: float, psi: float) -> tuple:
    """Body (FRD) -> NED rotation of ZYX Euler angles, row-major, as a 9-tuple of floats."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * st * cf,
            sp * ct, cp * cf + sp * st * sf, -cp * sf + sp * st * cf,
            -st, ct * sf, ct * cf)


def _rot(R, v) -> list:
    """R v for a row-major 9-tuple R."""
    return [R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
            R[6] * v[0] + R[7] * v[1] + R[8] * v[2]]


def _rot_t(R, v) -> list:
    """R^T v for a row-major 9-tuple R."""
    return [R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
            R[2] * v[0] + R[5] * v[1] + R[8] * v[2]]


class Autopilot:
    def __init__(self, params, config: AutopilotConfig, reference, rng: np.random.Generator):
        if config.kind not in KINDS:
            raise ValueError(f"controller kind must be one of {KINDS}, got {config.kind!r}")
        c = self.config = config
        self.p = params
        self.reference = reference
        self.period = 1.0 / c.rate
        self.gains = synthesise(c.Cf, c.Cg, c.K1, c.K2, c.H)
        self.observer = HighGainObserver(c.H, c.K1, c.K2, l1_hat=np.zeros(3), l2_hat=np.zeros(3))
        self.law = Backstepping(c.H, self.gains.b1, self.gains.b2, c.beta)
        self.gate = None
        if c.kind == "probability_gain":
            if c.P_schedule:
                sched = PiecewiseLinearP(*zip(*c.P_schedule))
            elif c.P_range:
                sched = RandomUniformP(*c.P_range)
            else:
                sched = ConstantP(c.P)
            self.gate = ProbabilityGain(c.K0, c.Ku, sched, self.period, rng, xi_shape=())
        self.pid = PID(c.pid_kp, c.pid_ki, c.pid_kd, u_max=c.accel_max, derivative_tau=c.pid_tau)
        self.alloc = VectoredThrustAllocation(params, c.allocation)
        self._m_body = (params["m"] - params["X_udot"], params["m"] - params["Y_vdot"],
                        params["m"] - params["Z_wdot"])     # nominal inertia per body axis (kg)
        self.net_buoyancy = params["B_minus_W"]             # fed forward along NED z (N)
        self._drag = params["X_uu"]        # kg/m: axial drag X = X_uu u|u| (X_uu < 0)
        # the thruster's own limits, mirrored to predict what it will apply (for the observer)
        self._thrust_decay = math.exp(-self.period / params["thrust_tau"])
        self._thrust_mean = params["thrust_tau"] / self.period * (1.0 - self._thrust_decay)
        self.thrust_state = 0.0           # predicted thrust (after the lag) at the period's start
        self.u_applied = np.zeros(3)      # acceleration applied over the last period (error coords)
        self.F_hydro = [0.0, 0.0, 0.0]    # estimated persistent hydrodynamic force (NED, N)
        self.n_steps = 0                  # control periods run
        self.n_saturated = 0              # ... of which saturated
        self._started = False
        self._v_ref = np.zeros(3)         # reference velocity of the last period

    def step(self, t: float, readings: dict) -> ControlOutput | None:
        """One control period at time t. Returns None until every sensor has reported once."""
        pos_xy, depth = readings["position"], readings["depth"]
        att, rate = readings["attitude"], readings["angular_rate"]
        if pos_xy is None or depth is None or att is None or rate is None:
            return None
        c, dt, p = self.config, self.period, self.p
        p_ref, v_ref, a_ref = self.reference(t)
        y = np.array([pos_xy[0], pos_xy[1], depth[0]]) - p_ref
        if not self._started:          # start the observer on the first reading, at rest
            self.observer.reset(y, -v_ref)
            self._started = True
            l1h, l2h = self.observer.l1_hat, self.observer.l2_hat
        else:
            # a corner of the reference path steps v_ref; the vehicle's velocity does not, so the
            # error rate l2 steps by -dv_ref (the impulse of a_ref, which eq. 12's input -a_ref
            # would carry in continuous time). Without this v_hat = l2^ + v_ref jumped at a 90 deg
            # corner to near zero surge for the observer's ~3 s transient: the allocation then
            # took the vehicle for stopped and dropped out of way-on steering.
            self.observer.l2_hat = self.observer.l2_hat - (v_ref - self._v_ref)
            l1h, l2h = self.observer.step(y, self.u_applied, dt)
        self._v_ref = v_ref               # (a fresh array from the reference each call)
        xi, P = 1.0, 1.0
        # u_law (before the gate) steers the hull with way on: the fins are not gated
        if c.kind == "pid":
            u_free = u_law = self.pid.step(y, dt)
        else:
            u_free = u_law = self.law.control(l1h, l2h)
            if self.gate is not None:
                u_free = self.gate.step(t, u_free)
                xi, P = float(self.gate.xi), float(self.gate.P)
        # From here on per-axis scalars (three-element numpy calls cost microseconds each).
        amax = c.accel_max
        uf = u_free.tolist()
        u = [min(amax, max(-amax, x)) for x in uf]
        clipped = u != uf
        ar = a_ref.tolist()
        a_cmd = [u[i] + ar[i] for i in range(3)]
        R = _rotation(*att.tolist())
        # F = M_e a_cmd + ff with M_e = R diag(m_body) R^T (the nominal inertia in NED)
        F_ned = _rot(R, [mb * x for mb, x in zip(self._m_body, _rot_t(R, a_cmd))])
        F_ned[2] += self.net_buoyancy
        v_hat = l2h + v_ref
        vh = v_hat.tolist()
        u_hat = R[0] * vh[0] + R[3] * vh[1] + R[6] * vh[2]     # estimated surge speed over ground
        # with way on: where to point. A corner of the path turns the reference's velocity at
        # once, the hull at yaw_rate_max: the turn starts path_lead early, on the velocity the
        # reference will have then (the law's position error still pulls toward the reference)
        g_a = self.alloc.g
        v_ahead = (self.reference(t + g_a.path_lead)[1] if g_a.path_lead > 0 else v_ref).tolist()
        ul, vr = u_law.tolist(), v_ref.tolist()
        v_want = [vh[i] + g_a.path_tau * (ul[i] + ar[i]) + (v_ahead[i] - vr[i]) for i in range(3)]
        cmd = self.alloc.allocate(F_ned, att, rate, u_hat, dt, v_want=v_want, a_max=c.accel_max,
                                  v_hat=vh)
        thruster_on = not (self.gate is not None and xi == 0.0 and c.K0 == 0.0)
        if not thruster_on:
            cmd.thrust = 0.0
        self.alloc.applied(cmd.thrust, dt)
        # What the thruster will apply over this period (thrust lag, gimbal slew, limits), as an
        # acceleration in error coordinates: the observer's input u (eq. 12). Feeding the applied
        # rather than the wanted acceleration keeps saturation and gating from winding it up.
        T_cmd = min(p["thrust_max"], max(p["thrust_min"], cmd.thrust))
        T_mean = T_cmd + (self.thrust_state - T_cmd) * self._thrust_mean
        self.thrust_state = T_cmd + (self.thrust_state - T_cmd) * self._thrust_decay
        a_, b_ = self.alloc.gimbal_sp      # where the gimbal gets to this period (slew-limited)
        cb = math.cos(b_)
        # With way on (weight w of the allocation), plus the hull's axial drag at the estimated
        # surge speed: it takes most of the thrust (0.8 N at 0.7 m/s), and an observer that does
        # not know it reads the unspent thrust as acceleration, ~0.07 m/s too fast, and the
        # vehicle trailed the reference by ~0.5 m. (At low speed the drag is through the water,
        # in the unknown current, and tiny: left out.)
        X_drag = self.alloc.way * self._drag * u_hat * abs(u_hat)
        F_thr = _rot(R, (T_mean * math.cos(a_) * cb + X_drag, T_mean * math.sin(a_) * cb,
                         -T_mean * math.sin(b_)))
        F_thr[2] -= self.net_buoyancy
        if c.disturbance_tau > 0:
            # the persistent hydrodynamic force (current drag, the crab's induced and cross-flow
            # drag) is minus the slow mean of the applied force: the vehicle does not accelerate
            # on average. The observer is told the net of the two (see the module docstring).
            k = dt / (c.disturbance_tau + dt)
            Fh = self.F_hydro
            for i in range(3):
                Fh[i] += k * (-F_thr[i] - Fh[i])
                F_thr[i] += Fh[i]
        # M_e^-1 F = R diag(m_body)^-1 R^T F
        acc = _rot(R, [f / mb for f, mb in zip(_rot_t(R, F_thr), self._m_body)])
        self.u_applied = np.array([acc[i] - ar[i] for i in range(3)])
        if c.kind == "pid":
            u = np.array(u)
            # anti-windup beyond the PID's own output clamp: where the thruster delivered less
            # than half the commanded acceleration on an axis and the error keeps pushing the
            # same way, this period's integration is taken back
            e = -y
            short = ((np.abs(self.u_applied) < 0.5 * np.abs(u)) & (np.sign(e) == np.sign(u))
                     & (np.abs(u_free) < c.accel_max))   # (clamped axes: PID did not integrate)
            self.pid.integral = np.where(short, self.pid.integral - e * dt, self.pid.integral)
        saturated = bool(clipped or (thruster_on and (
            T_cmd >= p["thrust_max"] - 1e-9 or (T_cmd <= p["thrust_min"] + 1e-9 and T_cmd < 0))))
        self.n_steps += 1
        self.n_saturated += saturated
        est = np.concatenate([l1h + p_ref, v_hat])
        return ControlOutput(cmd, xi, P, est, np.array(a_cmd), saturated)
