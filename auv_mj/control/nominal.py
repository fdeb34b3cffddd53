"""The controller's own model of the vehicle: what every gain is derived from.

Built from a parameter mapping that defaults to the table (models/remus100.toml) with the
scenario's `controller.model.<name>` overrides: never from the plant's parameters, so a model
error can be studied (e.g. the controller's added mass 20 % off the plant's). Everything here is
a named quantity of Prestero's model in SI units, body frame FRD, or a static consequence of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class NominalModel:
    m_axis: tuple            # (m - X_udot, m - Y_vdot, m - Z_wdot): inertia per body axis, kg
    I_pitch: float           # Iyy - M_qdot, kg m^2
    I_yaw: float             # Izz - N_rdot, kg m^2
    X_uu: float              # axial drag, X = X_uu u|u| (kg/m, < 0)
    Y_vv: float              # cross-flow drag (kg/m, < 0)
    Z_ww: float
    Y_uv: float              # hull lift, Y = Y_uv u v (kg/m, < 0)
    Z_uw: float
    M_uw: float              # Munk moment, M = M_uw u w (kg, > 0: destabilising)
    N_uv: float              # N = N_uv u v (kg, < 0: destabilising)
    N_uudr: float            # rudder yaw moment per u^2 rad (kg/rad)
    m: float                 # mass, kg
    Y_ur: float              # Y = Y_ur u r (kg: added mass and fin lift)
    Z_uq: float              # Z = Z_uq u q (kg: added mass and fin lift)
    N_ur: float              # N = N_ur u r (kg m)
    Y_uudr: float            # rudder side force per u^2 rad (kg/(m rad))
    M_uuds: float            # stern-plane pitch moment per u^2 rad (kg/rad)
    Z_uuds: float            # stern-plane heave force per u^2 rad (kg/(m rad))
    fin_max: float           # rad
    lever: float             # thrust point aft of the CB, -x_prop (m)
    righting: float          # hydrostatic pitch stiffness z_g m g (N m per sin theta)
    net_buoyancy: float      # B - W (N, positive rises)
    thrust_min: float        # N (negative: reversible)
    thrust_max: float        # N
    thrust_tau: float        # s
    tilt_max: float          # rad; pi/2 for the azimuthing variant (no cone)
    azimuthing: bool
    slew_rate: float         # rad/s per gimbal axis

    @classmethod
    def from_params(cls, p, thruster: str = "tilt_cone") -> "NominalModel":
        """The controller's model from a parameter table; ValueError naming the parameter if
        the controller cannot be built on it (REQUIRED_NONZERO, a positive righting moment, the
        thruster aft)."""
        for name, why in cls.REQUIRED_NONZERO.items():
            if p[name] == 0.0:
                raise ValueError(f"parameter {name!r} must be nonzero in the controller's model: {why}")
        if not p["zg"] * p["m"] * p["g"] > 0.0:
            raise ValueError("parameter 'zg' (with 'g') must make a positive righting moment zg m g "
                             "in the controller's model: the hovering pitch is held against it")
        if not p["x_prop"] < 0.0:
            raise ValueError("parameter 'x_prop' must be negative (the thruster aft of the centre) "
                             "in the controller's model: the tail's lever")
        az = thruster == "azimuthing"
        return cls(
            m_axis=(p["m"] - p["X_udot"], p["m"] - p["Y_vdot"], p["m"] - p["Z_wdot"]),
            I_pitch=p["Iyy"] - p["M_qdot"], I_yaw=p["Izz"] - p["N_rdot"],
            X_uu=p["X_uu"], Y_vv=p["Y_vv"], Z_ww=p["Z_ww"], Y_uv=p["Y_uv"], Z_uw=p["Z_uw"],
            M_uw=p["M_uw"], N_uv=p["N_uv"], N_uudr=p["N_uudr"],
            m=p["m"], Y_ur=p["Y_ur"], Z_uq=p["Z_uq"], N_ur=p["N_ur"], Y_uudr=p["Y_uudr"],
            M_uuds=p["M_uuds"], Z_uuds=p["Z_uuds"],
            fin_max=p["fin_max"], lever=-p["x_prop"], righting=p["zg"] * p["m"] * p["g"],
            net_buoyancy=p["B_minus_W"], thrust_min=p["thrust_min"], thrust_max=p["thrust_max"],
            thrust_tau=p["thrust_tau"], tilt_max=math.pi / 2 if az else p["tilt_max"],
            azimuthing=az, slew_rate=p["gimbal_rate_max"])

    # what the controller divides by (the flow from the force, the crab, the fins' authority)
    REQUIRED_NONZERO = {
        "X_uu": "the flow speed along the hull is read from the axial drag",
        "Y_vv": "the cross flow is read from the hull force (its drag term)",
        "Z_ww": "the cross flow is read from the hull force (its drag term)",
        "Y_uv": "the crab angle is the side force over the hull lift",
        "N_uv": "the crab's Munk moment sets the rudder's and the yaw loop's share",
        "N_uudr": "the rudders' yaw moment is allocated through it",
        "M_uuds": "the stern planes' pitch moment is allocated through it",
    }

    @property
    def reversible(self) -> bool:
        return self.thrust_min < 0

    @property
    def crossover_speed(self) -> float:
        """Flow speed u* at which the tail cannot make a steady vertical force: a tail force Z
        pitches the hull by l Z / (z_g W - M_uw u^2), whose lift |Z_uw| u^2 theta cancels Z when
        u^2 (|Z_uw| l + |M_uw|) = z_g W (0.36 m/s for REMUS). Below it the tail's vertical force
        acts directly (hover); above it the hull's pitch makes the vertical force (flight)."""
        return math.sqrt(self.righting / (abs(self.Z_uw) * self.lever + abs(self.M_uw)))

    def branch_speed(self, pitch_max: float) -> float:
        """Flow speed u_c (m/s, below u*) at which a held pitch makes as much steady vertical force
        in the flight sense as in the hover sense, within pitch_max. The force of a held pitch is
        F(theta) = (L - K) theta + D theta |theta|, L = |Z_uw| u^2, D = |Z_ww| u^2 (the pitched
        hull's cross-flow drag), K = (z_g W - |M_uw| u^2) / l; below u* (K > L) the hover branch
        gives at most (K - L)^2 / (4 D) (or its value at pitch_max), the flight branch
        D pitch_max^2 - (K - L) pitch_max (docs/control.md, the vertical near u*). 0.28 m/s for
        REMUS at 0.4 rad: the hover/flight blend is centred here."""
        lo, hi = 1e-6, self.crossover_speed
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            hover, flight = self._branch_forces(mid, pitch_max)
            lo, hi = (mid, hi) if flight < hover else (lo, mid)
        return 0.5 * (lo + hi)

    def _held_pitch_terms(self, u: float) -> tuple:
        """(L, K, D) of the held pitch's force map at flow speed u (branch_speed)."""
        u2 = u * u
        return (abs(self.Z_uw) * u2, (self.righting - abs(self.M_uw) * u2) / self.lever,
                abs(self.Z_ww) * u2)

    def _branch_forces(self, u: float, t: float) -> tuple:
        """(hover, flight): the largest steady vertical force of a pitch held within t (rad) at
        flow speed u in the hover sense (its peak (K - L)^2 / (4 D), or its value at t; none
        above u*), and in the flight sense at t."""
        L, K, D = self._held_pitch_terms(u)
        k = K - L
        hover = 0.0
        if k > 0.0:
            th = t if D <= 0.0 else min(t, k / (2.0 * D))
            hover = (k - D * th) * th
        return hover, (D * t - k) * t

    def held_pitch_force(self, theta: float, u: float) -> float:
        """Steady vertical force (N, up) of a pitch theta (rad, nose up) held by the tail at
        rest in a level flow of speed u (m/s): F = (L - K) theta + D theta |theta|, the hull's
        lift and the pitched hull's cross-flow drag less the tail force that holds the pitch
        against the righting and Munk moments (branch_speed)."""
        L, K, D = self._held_pitch_terms(u)
        return (L - K) * theta + D * theta * abs(theta)

    def flight_pitch(self, F: float, u: float) -> float:
        """The pitch (rad, nose up) on the flight branch of held_pitch_force whose force is F (N,
        up): the root with the sign of F. Above u* the only root; below it the branch starts at
        |theta| = (K - L) / D (a hull pitched less makes force the other way, hovering), so it
        jumps there across F = 0. 0 where there is no flight branch (at rest)."""
        L, K, D = self._held_pitch_terms(u)
        g = L - K
        if D <= 0.0:
            return F / g if g > 0.0 else 0.0
        return math.copysign((-g + math.sqrt(g * g + 4.0 * D * abs(F))) / (2.0 * D), F)

    def heave_capacity(self, u: float, pitch_max: float, cross_force: float) -> float:
        """The largest steady vertical force (N, either sense; the map is odd) a held pitch of at
        most pitch_max (rad) makes at rest in a flow of speed u (m/s), the tail's force holding
        it being at most cross_force (N; the tilt cone's): on the hover branch (below u*) at most
        its peak (K - L)^2 / (4 D), on the flight branch at the largest pitch allowed
        (docs/control.md, "A steady vertical load")."""
        K = self._held_pitch_terms(u)[1]     # the tail force per rad of pitch held
        t = pitch_max if K == 0.0 else min(pitch_max, cross_force / abs(K))
        return max(self._branch_forces(u, t))

    @property
    def percussion_offset(self) -> float:
        """How far ahead of the centre of gravity the centre of percussion of a tail cross force
        lies, I_yaw / (m_y l) (m): the point a turn made by the tail does not move. At rest a turn
        by dpsi moves the centre of gravity by this times dpsi, away from the side turned to."""
        return self.I_yaw / (self.m_axis[1] * self.lever)

    def hover_heave_gain(self, u: float) -> float:
        """Net steady vertical force per newton of tail vertical force at flow speed u (1 at
        rest, 0 at the crossover speed, negative above it)."""
        k_net = self.righting - abs(self.M_uw) * u * u
        if k_net <= 0:
            return -math.inf
        return 1.0 - abs(self.Z_uw) * u * u * self.lever / k_net

    def flight_heave_gain(self, u: float) -> float:
        """Net steady vertical force (N, positive up) per rad of nose-up pitch held by the tail at
        flow speed u: the hull lift less the tail force that holds the pitch."""
        return abs(self.Z_uw) * u * u - (self.righting - abs(self.M_uw) * u * u) / self.lever

    def crab_gain(self, u: float) -> float:
        """Side force per rad of crab at flow speed u (N/rad): hull lift |Y_uv| u^2 plus the tail
        force |N_uv| u^2 / l that holds the Munk moment, both toward the nose's side."""
        return (abs(self.Y_uv) + abs(self.N_uv) / self.lever) * u * u

    def crab_limit(self, u: float, allowance: float, cap: float) -> float:
        """The largest crab (heading off the flow, rad) at flow speed u whose Munk moment
        |N_uv| u^2 beta the rudders at fin_max and the tail can hold: the tail's cross force at
        the cone's rim for the drag-balancing thrust |X_uu| u^2 plus the axial `allowance` (N);
        at most `cap` (the azimuthing thruster: `cap`)."""
        uu = u * u
        if self.azimuthing or uu <= 0.0:
            return cap
        tail = self.lever * math.tan(self.tilt_max) * (abs(self.X_uu) * uu + allowance)
        return min(cap, (abs(self.N_uudr) * self.fin_max * uu + tail) / (abs(self.N_uv) * uu))

    def turn_curvature(self) -> float:
        """The largest path curvature (1/m) of a steady level turn the rudders at fin_max and the
        tail's cross force hold, from the linear sway-yaw equilibrium at any speed U (every term
        goes with U^2; beta = v/U, kappa = r/U, F the tail's cross force per U^2):
        0 = Y_uv beta + (Y_ur - m) kappa + Y_uudr delta + F,
        0 = N_uv beta + N_ur kappa + N_uudr delta - lever F.
        F is the cross force of the drag-balancing thrust |X_uu| U^2 tilted to the cone's rim (the
        alternation's allowance is left for the corrections; the azimuthing variant: fins only).
        For a hull unstable in yaw the actuators hold the turn against its tightening; a tighter
        turn locks."""
        det = self.Y_uv * self.N_ur - (self.Y_ur - self.m) * self.N_uv
        per_delta = (self.Y_uv * self.N_uudr - self.N_uv * self.Y_uudr) / det
        per_force = (self.Y_uv * -self.lever - self.N_uv) / det
        F = 0.0 if self.azimuthing else abs(self.X_uu) * math.tan(self.tilt_max)
        return abs(per_delta) * self.fin_max + abs(per_force) * F

    def turn_sideslip(self, kappa: float) -> float:
        """The sideslip beta = v/U (rad) of a steady level turn of curvature kappa (1/m, > 0 to
        starboard) held by the rudders, from the sway-yaw equilibrium of turn_curvature with the
        tail's force left out: negative in a turn to starboard (the nose inside the velocity, so
        that the hull's lift points to the centre). -0.108 rad at the tightest turn."""
        det = self.Y_uv * self.N_uudr - self.Y_uudr * self.N_uv
        by = -(self.Y_ur - self.m) * kappa
        bn = -self.N_ur * kappa
        return (by * self.N_uudr - self.Y_uudr * bn) / det

    def rotation_force(self, u: float, v: float, w: float, q: float, r: float) -> tuple:
        """The part of the force the observer's d^ describes (its axis inertia times the hull's
        acceleration, less the thrust) that the hull's pitch and yaw rates q, r (rad/s) make at
        the velocity through the water (u, v, w) (m/s, body): N, body. With m_i = m_axis[i] - m
        the added masses, (m_i) (omega x v_r) - omega x (m_i v_r) (the inertia acts on the
        acceleration through the water, the Kirchhoff force on its momentum) plus the fins' part
        of Y_ur, Z_uq: X = (m_y - m_x) v r - (m_z - m_x) w q, Y = (Y_ur + m_y) u r,
        Z = (Z_uq - m_z) u q. In a turn at 1 m/s this is the largest lateral force on the hull
        (40.7 u r N), which read as sideslip puts the current estimate off toward the turn's
        centre."""
        m0, m1, m2 = (mi - self.m for mi in self.m_axis)
        return ((m1 - m0) * v * r - (m2 - m0) * w * q, (self.Y_ur + m1) * u * r,
                (self.Z_uq - m2) * u * q)

    def side_force(self, u: float, v: float, w: float, q: float, r: float, rudder: float) -> float:
        """The hull force across the hull (N, body y) at the velocity through the water
        (u, v, w) (m/s, body), the rates q, r (rad/s) and the rudder angle (rad): lift
        Y_uv |u| v, cross-flow drag Y_vv v|v|, the rotation's force and the rudder's."""
        return (self.Y_uv * abs(u) * v + self.Y_vv * abs(v) * v
                + self.rotation_force(u, v, w, q, r)[1] + self.Y_uudr * u * u * rudder)

    def flow_from_force(self, X: float, Y: float, Z: float, u: float | None = None) -> tuple:
        """Velocity through the water (u_r, v_r, w_r), body FRD, whose nominal hydrodynamic force
        is (X, Y, Z) (N, body): X = X_uu u|u|, Y = Y_uv |u| v + Y_vv v|v| (and Z alike), inverted
        in closed form; with the axial flow u given, X is not used."""
        if u is None:
            u = math.copysign(math.sqrt(abs(X) / abs(self.X_uu)), -X)
        au = abs(u)
        out = [u]
        for F, c_lift, c_drag in ((Y, abs(self.Y_uv), abs(self.Y_vv)),
                                  (Z, abs(self.Z_uw), abs(self.Z_ww))):
            b = c_lift * au                    # |F| = c_drag s^2 + b s, s = |v|
            s = (-b + math.sqrt(b * b + 4.0 * c_drag * abs(F))) / (2.0 * c_drag)
            out.append(math.copysign(s, -F))
        return tuple(out)
