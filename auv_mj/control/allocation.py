"""From a commanded earth-frame force to thrust, gimbal angles and fin angles.

Why not a per-axis allocation
-----------------------------
The vehicle is underactuated: its one thruster sits at the tail (x_prop < 0), so a lateral
thrust component also yaws the hull, and the wrong way: thrust aimed to starboard pushes the
tail to starboard and turns the nose to port, away from the force wanted. The gimbal ties force
and moment rigidly: Y = T sin(a) cos(b) comes with N = -l Y, Z = -T sin(b) with M = l Z
(l = -x_prop = 0.72 m). Aiming the gimbal along the commanded force therefore fights itself.
What the hull can do is push along its own axis; so it must *point* where it has to push.

What this allocation does (per control period)
----------------------------------------------
1. Hull targets from the force's direction. The heading target is the direction of the
   horizontal commanded force, low-passed (`target_tau`): the direction of a small, noisy force
   changes faster than the hull can turn, and chasing it only stirs the water. Below
   `force_deadband` the direction is noise, and the previous target is held. The hull always
   faces the *low-passed* force (it never parks tail-first); with a reversible propeller
   (thrust_min < 0) the propeller pushes back along the hull axis for short, small corrections
   (braking), without the hull turning round. Turning toward the force direction is also what
   makes the hull's own lift work for the controller: a hull yawed by beta to the flow makes a
   side force 28.6 u_r^2 beta toward its nose (Y_uv), so at low speed in a current the lateral
   force comes mostly from small heading changes ("ferry gliding"), not from the thruster.
   The pitch target is the elevation of the force only with way on (weight `w` below); at low
   speed it is 0 (the hydrostatic righting moment, 5.9 N m/rad for REMUS, holds the hull level).
2. Attitude moments: PD on the measured attitude and rate toward the targets (plus the
   hydrostatic pitch moment fed forward); roll is left to the righting moment (CG below CB).
3. Fins first. Rudders and stern planes give N = N_uudr u_r^2 dr, M = M_uuds u_r^2 ds; they act
   on the speed through the water u_r, which for a vehicle holding station in a current is the
   current speed, not the (near-zero) ground speed. u_r is estimated without a flow sensor from
   the propulsion balance: at steady speed the thrust equals the drag |X_uu| u_r^2, so
   u_r_hat = max(|u_hat|, sqrt(|T_lowpassed| / |X_uu|)).
4. Gimbal for the rest. Gimbal yaw makes the yaw moment the rudders cannot (it needs thrust:
   N = -l T sin(a) cos(b)). Gimbal pitch does two jobs, blended by the way-on weight
   w = clip((u_r_hat - way_speed_lo) / (way_speed_hi - way_speed_lo), 0, 1):
   - at low speed (w = 0) it makes the vertical force directly, Z = -T sin(b): the righting
     moment keeps the hull level against the moment l Z that comes with it. (Pitching the hull
     instead would first push the wrong way: a nose-up moment is a downward force at the tail.)
   - with way on (w = 1) it makes the pitch moment the stern planes cannot (M = -l T sin(b)),
     and the vertical force comes from the pitched hull (thrust and hull lift).
5. Thrust. The projection of the commanded force on the hull axis (non-reversible: >= 0),
   raised to what the gimbal needs (|T| sin(gimbal_max) must reach the lateral/vertical
   component it is asked to make) but by at most `steer_thrust_max`: thrust spent on steering
   alone pushes the vehicle along, which the position loop then has to take back. With a
   reversible propeller the extra steering thrust takes the sign of the projection (the
   gimbal angle follows the sign, so the moment keeps its sign).

All inputs are measurements or estimates (attitude, rate, estimated surge speed) or what the
controller itself commanded; no true state and no current is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..frames import wrap_angle


def _f(default, doc: str, unit: str, **schema):
    """A dataclass field with its scenario documentation (read by the scenario schema)."""
    return field(default=default, metadata={"doc": doc, "unit": unit, **schema})


@dataclass
class AllocationGains:
    heading_kp: float = _f(1.5, "heading PD: yaw moment per rad of heading error", "N m/rad",
                           min=0.0)
    heading_kd: float = _f(4.0, "heading PD: yaw moment per rad/s of yaw rate", "N m s/rad",
                           min=0.0)
    pitch_kp: float = _f(4.0, "pitch PD: pitch moment per rad of pitch error", "N m/rad",
                         min=0.0)
    pitch_kd: float = _f(4.0, "pitch PD: pitch moment per rad/s of pitch rate", "N m s/rad",
                         min=0.0)
    pitch_max: float = _f(0.4, "largest pitch target (with way on)", "rad", min=0.0, max=1.5)
    force_deadband: float = _f(0.01, "below this (low-passed) horizontal force the heading "
                               "target is held", "N", min=0.0)
    target_tau: float = _f(2.0, "low-pass time constant of the force that sets the hull "
                           "targets", "s", min=0.0)
    end_tau: float = _f(20.0, "low-pass time constant of the force that decides which way along "
                        "the force's line the hull faces (braking does not turn it round)", "s",
                        min=0.0)
    yaw_rate_max: float = _f(0.1, "largest yaw rate the heading loop asks for", "rad/s", min=0.0)
    steer_thrust_max: float = _f(1.0, "most thrust spent on steering alone (beyond the force's "
                                 "projection on the hull axis)", "N", min=0.0)
    fin_speed_min: float = _f(0.05, "below this estimated speed through the water the fins are "
                              "left at zero", "m/s", min=0.0)
    way_speed_lo: float = _f(0.4, "speed through the water below which gimbal pitch makes the "
                             "vertical force directly and the pitch target is 0", "m/s", min=0.0)
    way_speed_hi: float = _f(0.7, "speed through the water above which gimbal pitch makes pitch "
                             "moment and the hull pitches toward the force", "m/s", min=0.0)
    speed_tau: float = _f(3.0, "low-pass time constant of the thrust used to estimate the "
                          "speed through the water", "s", min=0.0)


@dataclass
class ActuatorCommand:
    thrust: float = 0.0            # N along the propeller axis
    gimbal_yaw: float = 0.0        # rad
    gimbal_pitch: float = 0.0      # rad
    fins: tuple = (0.0, 0.0, 0.0, 0.0)   # rad: upper rudder, lower rudder, port, starboard


class VectoredThrustAllocation:
    """See the module docstring. `allocate` is called once per control period."""

    def __init__(self, params, gains: AllocationGains | None = None):
        self.p = params
        self.g = gains or AllocationGains()
        if self.g.way_speed_hi <= self.g.way_speed_lo:
            raise ValueError("allocation way_speed_hi must exceed way_speed_lo")
        self.lever = -params["x_prop"]          # thrust point aft of the CB (m)
        self.reversible = params["thrust_min"] < 0
        self.restoring_pitch = params["zg"] * params["m"] * params["g"]   # N m per sin(theta)
        self.drag = max(abs(params["X_uu"]), 1e-6)   # kg/m: axial drag X = X_uu u|u|
        self.sin_gmax = math.sin(params["gimbal_max"])
        self.psi_ref = None
        self.theta_ref = 0.0
        self.F_filt = None                      # low-passed commanded force (NED)
        self.F_slow = None                      # ... low-passed more slowly (horizontal)
        self.T_filt = 0.0                       # low-passed applied thrust (N)
        self.u_r = 0.0                          # last estimate of the speed through the water
        self.way = 0.0                          # last way-on weight w
        self.steer_sign = 1.0                   # sign of the thrust used for steering alone

    def reset(self, psi0: float) -> None:
        self.psi_ref, self.theta_ref = float(psi0), 0.0

    def applied(self, thrust: float, dt: float) -> None:
        """Tell the allocation the thrust actually commanded this period (after gating)."""
        k = dt / (self.g.speed_tau + dt)
        self.T_filt += k * (thrust - self.T_filt)

    def allocate(self, F_ned, attitude, rate, u_hat: float, dt: float, R=None) -> ActuatorCommand:
        """F_ned: wanted force (N, NED); attitude (phi, theta, psi); rate (p, q, r) body;
        u_hat: estimated surge speed over ground (m/s); R: body->NED rotation if at hand."""
        p, g = self.p, self.g
        phi, theta, psi = (float(a) for a in attitude)
        qr, rr = float(rate[1]), float(rate[2])
        Fn, Fe, Fd = (float(f) for f in F_ned)
        if self.psi_ref is None:
            self.reset(psi)
        cp, sp, ct, st = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
        # body-frame force (roll neglected: it stays small, CG below CB)
        Xb = Fn * cp * ct + Fe * sp * ct - Fd * st
        Zb = Fn * cp * st + Fe * sp * st + Fd * ct
        # speed through the water and the way-on weight
        u_r = max(abs(u_hat), math.sqrt(abs(self.T_filt) / self.drag))
        w = min(1.0, max(0.0, (u_r - g.way_speed_lo) / (g.way_speed_hi - g.way_speed_lo)))
        self.u_r, self.way = u_r, w
        # 1. hull targets from the low-passed force: its line from the fast filter, the end the
        #    hull faces from the slow one (a few seconds of braking must not turn the hull round:
        #    the reversible propeller brakes, or without one the current does)
        if self.F_filt is None:
            self.F_filt = [Fn, Fe, Fd]
            self.F_slow = [Fn, Fe]
        k = dt / (g.target_tau + dt)
        self.F_filt = [f + k * (x - f) for f, x in zip(self.F_filt, (Fn, Fe, Fd))]
        k = dt / (g.end_tau + dt)
        self.F_slow = [f + k * (x - f) for f, x in zip(self.F_slow, (Fn, Fe))]
        Gn, Ge, Gd = self.F_filt
        Gh = math.hypot(Gn, Ge)
        if Gh > g.force_deadband:
            if Gn * self.F_slow[0] + Ge * self.F_slow[1] < 0.0:
                Gn, Ge, Gd = -Gn, -Ge, -Gd      # braking: keep facing the slow force
            self.psi_ref = math.atan2(Ge, Gn)
        theta_f = math.atan2(-Gd, Gh) if math.hypot(Gh, Gd) > g.force_deadband else 0.0
        self.theta_ref = w * max(-g.pitch_max, min(g.pitch_max, theta_f))
        # 2. attitude moments (body FRD): N about z (yaw), M about y (pitch). Heading: a yaw
        #    rate toward the target, limited to yaw_rate_max (the moment at hand is small: a
        #    saturated PD would overshoot), then a rate loop.
        r_ref = 0.0
        if g.heading_kd > 0:
            r_ref = g.heading_kp / g.heading_kd * float(wrap_angle(self.psi_ref - psi))
            r_ref = max(-g.yaw_rate_max, min(g.yaw_rate_max, r_ref))
        N_d = g.heading_kd * (r_ref - rr)
        M_d = (g.pitch_kp * (self.theta_ref - theta) - g.pitch_kd * qr
               + self.restoring_pitch * math.sin(self.theta_ref))
        # 3. fins first, on the speed through the water
        uu = u_r * u_r
        fin_max = p["fin_max"]
        if u_r > g.fin_speed_min:
            dr = _clip(N_d / (p["N_uudr"] * uu), fin_max)
            ds = _clip(M_d / (p["M_uuds"] * uu), fin_max)
        else:
            dr = ds = 0.0
        N_rest = N_d - p["N_uudr"] * uu * dr
        M_rest = M_d - p["M_uuds"] * uu * ds
        # 4./5. what the gimbal is asked for, as force components across the propeller axis:
        #   lateral Y = -N_rest / l; vertical Z: low speed the force itself, way on the moment
        Y_g = -N_rest / self.lever
        Z_g = (1.0 - w) * Zb + w * (M_rest / self.lever)
        # thrust: the projection on the hull axis, raised to what the gimbal needs
        T = Xb if self.reversible else max(0.0, Xb)
        need = min(g.steer_thrust_max, math.hypot(Y_g, Z_g) / self.sin_gmax)
        if abs(T) < need:
            # steering thrust. Its sign flips only when the projection alone is big enough to
            # steer with: a sign that followed a near-zero, noisy projection would reverse the
            # gimbal's moment every few periods, faster than the gimbal can slew round.
            T = self.steer_sign * need
        elif self.reversible:
            self.steer_sign = 1.0 if T > 0 else -1.0
        T = max(p["thrust_min"], min(p["thrust_max"], T))
        a = b = 0.0
        if abs(T) > 1e-9:
            s = self.sin_gmax
            # thrust T (cos a cos b, sin a cos b, -sin b): Y = T sin a cos b, Z = -T sin b
            b = math.asin(max(-s, min(s, -Z_g / T)))
            a = math.asin(max(-s, min(s, Y_g / (T * math.cos(b)))))
        return ActuatorCommand(T, a, b, (dr, dr, ds, ds))


def _clip(x: float, lim: float) -> float:
    return max(-lim, min(lim, x))
