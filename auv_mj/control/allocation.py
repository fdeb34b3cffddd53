"""Allocation: from the wanted axial force, vertical force and moments to thrust, tilt and fins,
by solving the nominal actuator model under its limits, with explicit priorities.

Actuators (body FRD, about the CB): the rudders and stern planes give N = N_uudr u^2 dr and
M = M_uuds u^2 ds at the flow speed u; the thrust vector f = T d at the tail (lever l aft of
the CB) gives the force f and the moments N = -l f_y, M = l f_z.

1. Moments to the fins first (they cost no thrust), within fin_max.
2. The tail force wanted is f = (X, -N_rest / l, Z + M_rest / l): the axial force, and the
   cross force that makes the moments the fins could not (plus, hovering, the vertical force).
3. Tilt cone (the default): the cross force may be at most tan(tilt_max) times the axial force.
   The cross force is kept (yaw before pitch or vertical force) up to what the cone gives at the
   wanted axial force plus an allowance A; the axial force is raised to what the cross force
   needs. A reversible propeller spends that excess by alternating forward and reverse thrust
   with opposite tilt, which keeps the cross force's sign (the paper's three-rod tail,
   NOTES.md): a side is held until the axial impulse it adds beyond the wanted reaches
   E = m_x dither_speed, a sigma-delta modulation whose mean axial force is the wanted one.
   A side change swings the tilt across the cone in t_s = 2 tilt_max / slew_rate, so a side is
   held at least t_s, and A = E / t_s: the surge jitters by about dither_speed. Like every
   bandwidth, E and A scale with the bandwidth schedule's factor (design.py; 1 holding station):
   above the crossover speed the jitter accepted is the same fraction of the speed, and the
   yaw authority the alternation gives grows with it. Where the
   cone holds f on the other side (the axial force wanted changed sign), the propeller
   reverses at once. The azimuthing variant has no cone: f is made as it is.
4. The gimbal slews at most slew_rate per axis: the thrust is f's projection on where the gimbal
   will be after this period, so it never pushes the wrong way while tilting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .design import Gains
from .nominal import NominalModel


@dataclass
class ActuatorCommand:
    thrust: float = 0.0            # N along the propeller axis
    gimbal_yaw: float = 0.0        # rad
    gimbal_pitch: float = 0.0      # rad
    fins: tuple = (0.0, 0.0, 0.0, 0.0)   # rad: upper rudder, lower rudder, port, starboard


class TailAllocation:
    def __init__(self, model: NominalModel, gains: Gains, speed_floor: float):
        self.m, self.g = model, gains
        self.speed_floor = speed_floor
        self.gimbal_sp = [0.0, 0.0]        # where the gimbal will be (slew-limited), rad
        self.side = 1.0                    # forward (1) or reverse (-1) thrust
        self.impulse = 0.0                 # axial impulse beyond the wanted while dithering, N s
        self.impulse_max = gains.dither_impulse
        self.swing_time = gains.swing_time
        self.held = 0.0                    # time the present side has been held, s
        self._t = math.tan(model.tilt_max) if not model.azimuthing else math.inf
        self.scale = 1.0                   # the bandwidth schedule's factor (design.py)

    def allocate(self, X: float, Z: float, N: float, M: float, u: float, w: float,
                 dt: float) -> ActuatorCommand:
        """X, Z: axial and direct vertical force wanted of the tail (N); N, M: yaw and pitch
        moment wanted (N m); u: flow speed (m/s); w: flight weight (the pitch moment's tail share
        is w-weighted: hovering, the tail's vertical force is Z); dt: the control period."""
        m = self.m
        uu = u * u
        fin_uu = max(u, self.speed_floor) ** 2
        dr = max(-m.fin_max, min(m.fin_max, N / (m.N_uudr * fin_uu)))
        ds = max(-m.fin_max, min(m.fin_max, M / (m.M_uuds * fin_uu)))
        N_rest = N - m.N_uudr * uu * dr
        M_rest = M - m.M_uuds * uu * ds
        fy = -N_rest / m.lever
        fz = Z + w * M_rest / m.lever
        T, a, b = self._thrust_vector(X, fy, fz, dt)
        return ActuatorCommand(T, a, b, (dr, dr, ds, ds))

    def _thrust_vector(self, fx: float, fy: float, fz: float, dt: float) -> tuple:
        """(thrust, gimbal yaw, gimbal pitch) for the tail force (fx, fy, fz), body FRD."""
        m = self.m
        side = 1.0
        if not m.azimuthing:
            t = self._t
            avail = self.cross_capacity(fx)               # 3. cross force, yaw first
            fy = max(-avail, min(avail, fy))
            zmax = math.sqrt(max(0.0, avail * avail - fy * fy))
            fz = max(-zmax, min(zmax, fz))
            need = math.hypot(fy, fz) / t                # the axial force the cross force needs
            side = self.side
            self.held += dt
            if not m.reversible:
                side = 1.0
                fx = max(fx, need)
            elif need <= abs(fx):                         # the cone holds f: no excess
                side = math.copysign(1.0, fx) if fx != 0 else side
                self.impulse = 0.0
            else:                                         # dither
                if side * self.impulse > self.scale * self.impulse_max and self.held >= self.swing_time:
                    side = -side
                excess = side * need - fx
                self.impulse += excess * dt
                fx = side * need
            if side != self.side:
                self.side, self.held = side, 0.0
        elif m.reversible and fx < 0:
            side = -1.0
        sp = self.gimbal_sp
        F = math.sqrt(fx * fx + fy * fy + fz * fz)
        if F > 1e-9:
            # the propeller axis: along f for forward thrust, against it for reverse
            dx, dy, dz = side * fx / F, side * fy / F, side * fz / F
            a_t, b_t = math.atan2(dy, dx), math.asin(max(-1.0, min(1.0, -dz)))
            if m.azimuthing:          # continuous yaw: the nearest equivalent angle
                a_t += 2 * math.pi * round((sp[0] - a_t) / (2 * math.pi))
        else:
            a_t, b_t = sp
        step = m.slew_rate * dt
        sp[0] += max(-step, min(step, a_t - sp[0]))
        sp[1] += max(-step, min(step, b_t - sp[1]))
        a, b = sp
        T = fx * math.cos(a) * math.cos(b) + fy * math.sin(a) * math.cos(b) - fz * math.sin(b)
        lo, hi = (0.0, m.thrust_max) if side > 0 else (m.thrust_min, 0.0)
        return max(lo, min(hi, T)), a_t, b_t

    def cross_capacity(self, fx: float) -> float:
        """The largest cross force (N) the tail makes with the axial force fx (N) wanted: the
        cone's tan(tilt_max) times that force plus the alternation's allowance (unbounded for
        the azimuthing thruster)."""
        if self.m.azimuthing:
            return math.inf
        return self._t * (abs(fx) + self.scale * self.g.dither_force)

    def mean_force(self, T_mean: float) -> tuple:
        """Body force (N) of a thrust T_mean along where the gimbal is."""
        a, b = self.gimbal_sp
        cb = math.cos(b)
        return (T_mean * math.cos(a) * cb, T_mean * math.sin(a) * cb, -T_mean * math.sin(b))
