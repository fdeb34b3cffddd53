"""Estimation: the paper's high-gain observer per NED axis, extended by the lumped disturbance;
the flow and current it implies (FlowEstimate); the current from the fixes through the nominal
hull (CurrentFilter).

Per axis the plant of eq. (5) with its unknown f2 lumped into a slowly varying acceleration d
(current drag, hull lift, model error):

    p' = v,   v' = a + d,   d' = 0,          y = p  (position fix or depth; v, d not measured)

a is the acceleration the thruster applies (known to the controller through its nominal model).
This is the extended-state high-gain observer (Khalil & Praly 2014, "High-gain observers in
nonlinear feedback control", Int. J. Robust Nonlinear Control 24: sec. 5; Freidovich & Khalil
2008): the paper's eq. (12) observer of (l1, l2) plus one integrator for d. Its continuous-time
poles are the paper's H-scaled pair, here both at -omega_o, and a slower one at -omega_d for
the disturbance (whose estimate would otherwise carry the fix noise times omega^3).

Discrete form, exact for sampled fixes: between fixes the estimate is predicted with the
applied acceleration (exact zero-order hold, Phi(dt)); when a fix arrives, T after the previous
one, it is corrected with the gain that puts the fix-to-fix error dynamics at exp(s_i T), the
sampled images of the continuous poles. So the observer is the continuous design at any fix
rate, and a 1 Hz fix is not held for a second as if it were the present position.
It estimates the vehicle's own position and velocity (not the error to the reference), so a
corner of the reference path moves nothing in it.
"""

from __future__ import annotations

import math

import numpy as np

from ..frames import body_to_ned, rot, rot_t, wrap_scalar
from ..jit import njit


def _phi(T: float) -> np.ndarray:
    return np.array([[1.0, T, 0.5 * T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])


def correction_gain(T: float, poles) -> tuple:
    """L such that the error from fix to fix, e+ = Phi(T) (I - L C) e, has the eigenvalues
    exp(s_i T) (Ackermann's formula on (Phi, C), C = [1, 0, 0])."""
    Phi = _phi(T)
    z = np.exp(np.asarray(poles, float) * T)
    coeff = np.poly(z)                                     # monic, highest power first
    alpha = sum(c * np.linalg.matrix_power(Phi, 3 - i) for i, c in enumerate(coeff))
    C = np.array([1.0, 0.0, 0.0])
    O = np.vstack([C, C @ Phi, C @ Phi @ Phi])
    L_pred = alpha @ np.linalg.solve(O, np.array([0.0, 0.0, 1.0]))
    return tuple(float(x) for x in np.linalg.solve(Phi, L_pred))


class ExtendedObserver:
    """Three independent axes (x, y, z NED), each (p^, v^, d^)."""

    def __init__(self, omega_o: float, omega_d: float, depth: tuple | None = None):
        """Poles (-omega_o, -omega_o, -omega_d) on x and y; on the depth axis those of
        `depth` = (omega_o, omega_d) if given (a depth sensor of its own noise)."""
        wz = (omega_o, omega_d) if depth is None else depth
        if not (omega_o > 0 and omega_d > 0 and wz[0] > 0 and wz[1] > 0):
            raise ValueError("observer bandwidths omega_o and omega_d must be positive")
        xy = (-omega_o, -omega_o, -omega_d)
        self.axis_poles = (xy, xy, (-wz[0], -wz[0], -wz[1]))
        self.scale = 1.0                        # the bandwidth schedule's factor (design.py)
        self.p = [0.0, 0.0, 0.0]
        self.v = [0.0, 0.0, 0.0]
        self.d = [0.0, 0.0, 0.0]
        self.last_fix = [None, None, None]      # time of the last fix used, per axis
        self._gains: dict = {}

    def reset(self, p, v=(0.0, 0.0, 0.0), t: float = 0.0) -> None:
        self.p = [float(x) for x in p]
        self.v = [float(x) for x in v]
        self.d = [0.0, 0.0, 0.0]
        self.last_fix = [t, t, t]

    def predict(self, a, dt: float) -> None:
        """Advance dt with the applied acceleration a (NED, held over dt)."""
        h = 0.5 * dt * dt
        for i in range(3):
            acc = a[i] + self.d[i]
            self.p[i] += self.v[i] * dt + h * acc
            self.v[i] += dt * acc

    def correct(self, axis: int, y: float, t: float) -> None:
        """A fix y of axis `axis` taken at time t (the present estimate's time)."""
        T = t - self.last_fix[axis]
        self.last_fix[axis] = t
        if T <= 0:
            return
        # (the scale rounded to 1 %: the gains are cached, and a finer schedule changes nothing)
        poles = self.axis_poles[axis]
        key = (round(T, 6), round(self.scale, 2), poles)
        L = self._gains.get(key)
        if L is None:
            if len(self._gains) > 512:
                self._gains.clear()
            L = self._gains[key] = correction_gain(key[0], [key[1] * s for s in poles])
        e = y - self.p[axis]
        self.p[axis] += L[0] * e
        self.v[axis] += L[1] * e
        self.d[axis] += L[2] * e


class FlowEstimate:
    """The current c^ (NED) and the flow speed along the hull, from the observer's disturbance.

    The hydrodynamic force is M d^ (M the nominal inertia per body axis); inverting the nominal
    drag and lift (NominalModel.flow_from_force) gives the velocity through the water v_r, and
    c^ = v^ - R v_r, low-passed at omega_d. d^ is the true disturbance through the observer's
    error dynamics, d^ / d = w_o^2 w_d / ((s + w_o)^2 (s + w_d)), so it describes the hull of
    ~(2 / w_o + 1 / w_d) ago: it is read with the attitude and the velocity passed through the
    same three poles (with the present ones a turning hull reads its own turn as a current), and
    the cross forces that are not the flow's, the hull's own rotation
    (NominalModel.rotation_force) and the fins, are taken out of it through them too (exactly:
    they enter linearly). The poles are the observer's horizontal ones, scaled with it
    (`scale`); the current belongs to the water: its low pass is the unscheduled omega_d.
    A hydrodynamic force the observer was told as thrust is not in d^: it is put back the same
    way. Before the first update the current is unknown; the lags start at the first readings,
    the forces read out of d^ at 0, as d^ does."""

    def __init__(self, model, omega_d: float, lag_poles: tuple | None = None):
        """`lag_poles`: the observer's poles as rates (1/s, positive; default (omega_d,))."""
        if not omega_d > 0:
            raise ValueError("the disturbance bandwidth omega_d must be positive")
        self.model = model
        self.omega_d = omega_d
        self.lag_poles = tuple(lag_poles) if lag_poles is not None else (omega_d,)
        if not all(w > 0 for w in self.lag_poles):
            raise ValueError("the observer's poles must be positive rates")
        self.current = (0.0, 0.0, 0.0)
        self._lag = None                  # per pole: [psi, theta, v, rotation + fins accel] (NED)

    def update(self, phi: float, theta: float, psi: float, R, v, d, dt: float,
               across_only: bool = False, q: float = 0.0, r: float = 0.0,
               scale: float = 1.0, fins: tuple = (0.0, 0.0), told: tuple = (0.0, 0.0)) -> tuple:
        """One control period dt (s) with the attitude (rad; R its body-to-NED rotation as a
        9-tuple), the observer's velocity v and disturbance d (NED), the pitch and yaw rates q, r
        (rad/s), the observer's bandwidth factor `scale` and the mean rudder and stern plane
        last commanded, `fins` (rad): the forces of those last two are taken out of d^ first;
        `told`: the hull's hydrodynamic force (Y, Z; N, body) the observer was told over the
        last period as if it were thrust (the side force holding station, the angle-of-attack
        lift in flight), put back.
        Returns (c^, u_r): the current (m/s, NED) and the flow speed along the hull in the
        present attitude (m/s).
        `across_only`: correct c^ across the hull only (in transit: the axial residual there is
        the hull's manoeuvring forces the drag inversion leaves out, not current)."""
        m = self.model
        k = dt * self.omega_d / (1.0 + dt * self.omega_d)
        ma, f = m.m_axis, self.current
        # the rates' and the fins' force across the hull at the present flow, as d^ holds it:
        # through the observer's poles. (Not the axial (m_y - m_x) v r: its v is c^'s own, and
        # along the hull a tenth of a newton is a quarter of a m/s; fed back, it made a loop.)
        vr = rot_t(R, [v[0] - f[0], v[1] - f[1], v[2] - f[2]])
        fr = m.rotation_force(vr[0], vr[1], vr[2], q, r)
        uu = vr[0] * vr[0]
        fy = fr[1] + m.Y_uudr * uu * fins[0] - told[0]
        fz = fr[2] + m.Z_uuds * uu * fins[1] - told[1]
        x = [psi, theta, list(v), rot(R, [0.0, fy / ma[1], fz / ma[2]])]
        first = self._lag is None
        if first:                         # (d^ starts at 0: so do the forces read out of it)
            self._lag = [[x[0], x[1], list(x[2]), [0.0, 0.0, 0.0]] for _ in self.lag_poles]
        else:
            for w, lg in zip(self.lag_poles, self._lag):
                kl = dt * scale * w / (1.0 + dt * scale * w)
                lg[0] = wrap_scalar(lg[0] + kl * wrap_scalar(x[0] - lg[0]))
                lg[1] += kl * (x[1] - lg[1])
                for a, b in ((lg[2], x[2]), (lg[3], x[3])):   # (written out: per control period)
                    a[0] += kl * (b[0] - a[0])
                    a[1] += kl * (b[1] - a[1])
                    a[2] += kl * (b[2] - a[2])
                x = lg
        lg = self._lag[-1]
        R_l = body_to_ned(phi, lg[1], lg[0])
        a = lg[3]
        d_b = rot_t(R_l, [d[0] - a[0], d[1] - a[1], d[2] - a[2]])
        vl = lg[2]
        # across the hull only: the axial flow is the hull's own through the current estimate
        u = rot_t(R_l, [vl[0] - f[0], vl[1] - f[1], vl[2] - f[2]])[0] if across_only else None
        vr_ned = rot(R_l, m.flow_from_force(ma[0] * d_b[0], ma[1] * d_b[1], ma[2] * d_b[2], u))
        c = [vl[0] - vr_ned[0], vl[1] - vr_ned[1], vl[2] - vr_ned[2]]
        if not first:
            c = [f[0] + k * (c[0] - f[0]), f[1] + k * (c[1] - f[1]), f[2] + k * (c[2] - f[2])]
        self.current = tuple(c)
        u_r = abs(rot_t(R, [v[0] - c[0], v[1] - c[1], v[2] - c[2]])[0])
        return self.current, u_r


@njit
def _hull_accel(x, psi, r, rudder, hp, out_a, out_G):
    """The nominal hull's acceleration across the horizontal plane at the state x = (p_N, p_E,
    v_N, v_E, c_N, c_E) (out_a, NED, m/s^2) and its Jacobian with respect to the velocity
    through the water, G = d a / d (v - c) (out_G, 2x2, NED). hp = (X_uu, Y_uv, Y_vv, Y_ur + m_y,
    Y_uudr, m_x, m_y): axial drag X_uu u|u|; across the hull the lift Y_uv |u| v, the cross-flow
    drag Y_vv v|v|, the yaw rate's force (Y_ur + m_y) u r and the rudder's Y_uudr u^2 rudder."""
    cp, sp = math.cos(psi), math.sin(psi)
    wn, we = x[2] - x[4], x[3] - x[5]
    u, s = cp * wn + sp * we, -sp * wn + cp * we
    au, as_ = abs(u), abs(s)
    X = hp[0] * u * au
    Y = hp[1] * au * s + hp[2] * as_ * s + hp[3] * u * r + hp[4] * u * u * rudder
    ax, ay = X / hp[5], Y / hp[6]
    out_a[0] = cp * ax - sp * ay
    out_a[1] = sp * ax + cp * ay
    # body Jacobian B = d(ax, ay) / d(u, s), then G = R B R^T
    b00 = 2.0 * hp[0] * au / hp[5]
    b10 = (hp[1] * math.copysign(1.0, u) * s + hp[3] * r + 2.0 * hp[4] * u * rudder) / hp[6]
    b11 = (hp[1] * au + 2.0 * hp[2] * as_) / hp[6]
    # R B = [[cp b00 - sp b10, -sp b11], [sp b00 + cp b10, cp b11]]
    m00, m01 = cp * b00 - sp * b10, -sp * b11
    m10, m11 = sp * b00 + cp * b10, cp * b11
    out_G[0, 0] = m00 * cp - m01 * sp
    out_G[0, 1] = m00 * sp + m01 * cp
    out_G[1, 0] = m10 * cp - m11 * sp
    out_G[1, 1] = m10 * sp + m11 * cp


@njit
def _filter_predict(x, P, a_thrust, psi, r, rudder, hp, q_v, q_c, dt):
    """Advance (x, P) by dt: Heun on x' = (v, a_thrust + a_hull(x), 0), and
    P <- F P F^T + Q dt with F = I + dt J + dt^2 J^2 / 2, J the model's Jacobian."""
    a0, G = np.empty(2), np.empty((2, 2))
    _hull_accel(x, psi, r, rudder, hp, a0, G)
    x1 = x.copy()
    x1[0] += dt * x[2]
    x1[1] += dt * x[3]
    x1[2] += dt * (a_thrust[0] + a0[0])
    x1[3] += dt * (a_thrust[1] + a0[1])
    a1, G1 = np.empty(2), np.empty((2, 2))
    _hull_accel(x1, psi, r, rudder, hp, a1, G1)
    x[0] += 0.5 * dt * (x[2] + x1[2])
    x[1] += 0.5 * dt * (x[3] + x1[3])
    x[2] += 0.5 * dt * (2.0 * a_thrust[0] + a0[0] + a1[0])
    x[3] += 0.5 * dt * (2.0 * a_thrust[1] + a0[1] + a1[1])
    J = np.zeros((6, 6))
    J[0, 2] = J[1, 3] = 1.0
    J[2:4, 2:4] = G
    J[2:4, 4:6] = -G
    F = np.eye(6) + dt * J + 0.5 * dt * dt * (J @ J)
    P[:, :] = F @ P @ F.T
    P[2, 2] += q_v * dt
    P[3, 3] += q_v * dt
    P[4, 4] += q_c * dt
    P[5, 5] += q_c * dt


@njit
def _filter_correct(x, P, y, var, k):
    """A measurement y of the states (k, k + 1) (k = 0: a position fix p_N, p_E; k = 2: a
    velocity v_N, v_E) of variance var per axis: the Kalman update, P symmetric."""
    S00, S01, S11 = P[k, k] + var, P[k, k + 1], P[k + 1, k + 1] + var
    det = S00 * S11 - S01 * S01
    i00, i01, i11 = S11 / det, -S01 / det, S00 / det
    e0, e1 = y[0] - x[k], y[1] - x[k + 1]
    K = np.empty((6, 2))
    for i in range(6):
        K[i, 0] = P[i, k] * i00 + P[i, k + 1] * i01
        K[i, 1] = P[i, k] * i01 + P[i, k + 1] * i11
        x[i] += K[i, 0] * e0 + K[i, 1] * e1
    PH = P[k:k + 2, :].copy()
    for i in range(6):
        for j in range(6):
            P[i, j] -= K[i, 0] * PH[0, j] + K[i, 1] * PH[1, j]
    for i in range(6):
        for j in range(i + 1, 6):
            P[i, j] = P[j, i] = 0.5 * (P[i, j] + P[j, i])


class CurrentFilter:
    """The horizontal current from position fixes or measured velocities over ground (a DVL's)
    through the nominal hull: an extended Kalman filter of x = (p_N, p_E, v_N, v_E, c_N, c_E)
    with

        p' = v,   v' = a + R(psi) M^-1 f0(R(psi)^T (v - c)),   c' = w_c,

    a the acceleration the thrust applies (what the autopilot tells its observer), f0 the
    nominal hull force in the yaw frame (`_hull_accel`: axial drag; across the hull lift,
    cross-flow drag, the yaw rate's and the rudder's force), q_v the density of the forces f0
    leaves out (m^2/s^3), q_c the current's wander (m^2/s^3), fixes of variance `fix_var` (m^2)
    per axis (`correct`), velocities of the variance given with each (`correct_velocity`).
    The Jacobian is analytic; the arithmetic is compiled (jit.py). At one heading a flow across
    the hull and one along it can make nearly the same force (the axial drag is weak): the
    current's direction is learnt as the heading changes. The autopilot tells its
    observer the side force at this current (docs/control.md history 25)."""

    def __init__(self, model, q_v: float, q_c: float, fix_var: float | None):
        """fix_var None: no position fixes (velocities only)."""
        if not (q_v > 0 and q_c > 0 and (fix_var is None or fix_var > 0)):
            raise ValueError("the filter's noise densities and the fix variance must be positive")
        self.model = model
        self.q_v, self.q_c = float(q_v), float(q_c)
        self.fix_var = None if fix_var is None else float(fix_var)
        m = model
        self._hp = np.array([m.X_uu, m.Y_uv, m.Y_vv, m.Y_ur + (m.m_axis[1] - m.m), m.Y_uudr,
                             m.m_axis[0], m.m_axis[1]], float)
        self.x = np.zeros(6)
        self.P = np.zeros((6, 6))
        self.ready = False
        self._a = np.zeros(2)
        self._y = np.zeros(2)

    def reset(self, p, sd_v: float = 0.1, sd_c: float = 0.3) -> None:
        """Start at the fix p (N, E) at rest, with the velocity and current sd given (m/s)."""
        self.x[:] = (p[0], p[1], 0.0, 0.0, 0.0, 0.0)
        # (without position fixes the position is never observed, nor does it enter the rest)
        var_p = 1.0 if self.fix_var is None else self.fix_var
        self.P[:, :] = np.diag([var_p] * 2 + [sd_v * sd_v] * 2 + [sd_c * sd_c] * 2)
        self.ready = True

    def predict(self, a_ne, psi: float, r: float, rudder: float, dt: float) -> None:
        """Advance dt (s) with the thrust's acceleration a_ne (N, E; m/s^2), the heading psi and
        yaw rate r (rad, rad/s) and the mean rudder angle (rad), held over dt."""
        if dt > 0:
            self._a[0], self._a[1] = a_ne[0], a_ne[1]
            _filter_predict(self.x, self.P, self._a, psi, r, rudder, self._hp, self.q_v,
                            self.q_c, dt)

    def correct(self, p) -> None:
        """A position fix p (N, E; m)."""
        if self.fix_var is None:
            raise ValueError("this current filter was built without position fixes")
        self._y[0], self._y[1] = p[0], p[1]
        _filter_correct(self.x, self.P, self._y, self.fix_var, 0)

    def correct_velocity(self, v, var: float) -> None:
        """A measured velocity over ground v (N, E; m/s) of variance var (m^2/s^2) per axis: a
        DVL's with bottom lock, turned to NED."""
        self._y[0], self._y[1] = v[0], v[1]
        _filter_correct(self.x, self.P, self._y, float(var), 2)

    @property
    def current(self) -> tuple:
        return float(self.x[4]), float(self.x[5])
