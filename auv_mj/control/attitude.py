"""Attitude: heading and pitch loops, from targets to the yaw and pitch moments wanted.

Each is a PD on the measured angle and rate that places the closed loop of the nominal axis,
I theta'' = -k(u) theta + M, at natural frequency omega_a with damping zeta (design.py):
the hydrodynamic stiffness k(u) at the estimated flow speed u is compensated in the
proportional gain (not below zero), and its value at the target fed forward.

    pitch: k = z_g W - |M_uw| u^2     (righting less the Munk moment; negative in fast flow)
    yaw:   k = -|N_uv| u^2            (the Munk moment turns the hull broadside to the flow)

Pitch may add integral action, a third real pole at the designed disturbance pole (design.py):
the tail delivers the pitch moment only part of the time (the probability gain's thruster-off
periods, the alternation's swings), and on the PD pair alone a moment short by a fraction holds
the pitch off its target. The integral runs while the tail holds the pitch (the flight weight
w; hovering, the tail makes the vertical force and the pitch is its by-product) and relaxes at
its own pole otherwise. The autopilot uses it holding station on the current filter's flow
speed; in transit and on the force inversion's flow speed it keeps the PD pair (w None), where
the integral measured worse (docs/control.md history 27).

The yaw loop has its own factor on the schedule's (yaw_scale): holding station in flight the
crab is the position law's lateral actuator, and the yaw loop speeds up with the flow above the
flight's onset, as the crab a given force needs shrinks (design.py).

Roll is left to the righting moment (CG below CB).
"""

from __future__ import annotations

import math

from ..frames import wrap_scalar
from .design import DesignChoices, Gains
from .nominal import NominalModel


class AttitudeControl:
    def __init__(self, model: NominalModel, choices: DesignChoices, gains: Gains):
        self.m, self.c, self.g = model, choices, gains
        self.scale = 1.0                  # the bandwidth schedule's factor: the pitch loop's
        self.yaw_scale = 1.0              # the yaw loop's (the schedule's, or the crab's)
        self.pitch_integral = 0.0         # rad s

    def step(self, psi_ref: float, theta_ref: float, psi: float, theta: float, q: float,
             r: float, u: float, alpha_ref: float = None, r_ref: float = 0.0,
             beta_ref: float = 0.0, w: float | None = None,
             dt: float = 0.0) -> tuple[float, float]:
        """(N, M): yaw and pitch moment wanted (N m, body FRD) at flow speed u (m/s); the Munk
        moment fed forward at the angle of attack alpha_ref (default: theta_ref, a flow that is
        horizontal); r_ref, beta_ref: the yaw rate and sideslip targets (rad/s, rad; a steady
        turn's, in transit), whose moments (yaw damping, Munk) are fed forward; w: the flight
        weight, the pitch integral's share (None: the PD pair alone); dt: the period it
        integrates over (0: none)."""
        if alpha_ref is None:
            alpha_ref = theta_ref
        m, g, s, sy = self.m, self.g, self.scale, self.yaw_scale
        uu = u * u
        wy = sy * g.attitude_omega
        k_yaw = -abs(m.N_uv) * uu
        # (on the rate error: a target turning at r_ref, tracked on -kd r, lags by kd r_ref / kp,
        # 14 deg in the tightest turn at 1 m/s; the steady turn's moments fed forward: its yaw
        # damping N_ur u r and the Munk moment N_uv u^2 beta of its sideslip)
        N = (m.I_yaw * wy * wy - k_yaw) * wrap_scalar(psi_ref - psi) - sy * g.yaw_kd * (r - r_ref) \
            - m.N_ur * u * r_ref - m.N_uv * uu * beta_ref
        wa = s * g.attitude_omega
        k_pitch = m.righting - abs(m.M_uw) * uu
        if w is None:                     # the PD pair alone
            self.pitch_integral = 0.0
            return N, (max(0.0, m.I_pitch * wa * wa - k_pitch) * (theta_ref - theta)
                       - s * g.pitch_kd * q
                       + m.righting * math.sin(theta_ref) - abs(m.M_uw) * uu * alpha_ref)
        # the pair and the integral's pole: (s^2 + 2 zeta wa s + wa^2)(s + wi)
        wi = s * g.pitch_omega_i
        e = theta_ref - theta
        ig = self.pitch_integral
        self.pitch_integral = ig + dt * (w * e - (1.0 - w) * wi * ig)
        kp = m.I_pitch * wa * (wa + 2.0 * self.c.attitude_damping * wi) - k_pitch
        M = (max(0.0, kp) * e - s * (g.pitch_kd + m.I_pitch * g.pitch_omega_i) * q
             + s ** 3 * g.pitch_ki * ig
             + m.righting * math.sin(theta_ref) - abs(m.M_uw) * uu * alpha_ref)
        return N, M
