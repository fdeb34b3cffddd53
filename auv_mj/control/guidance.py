"""Guidance: from the force the position law wants to heading and pitch targets and the forces
left for the tail.

The hull can push only along itself (the tail tilts its thrust by at most tilt_max, and a cross
force at the tail turns the hull the wrong way), so it must point where it has to push, and its
own lift does the rest:

* Base heading, holding station: into the current c^ estimated from the observer's disturbance;
  in still water (no flow to lie in) along the force wanted, either way along the hull with a
  reversible propeller. It is re-aimed only when more than 2 crab_max off (a current from
  astern or abeam), in still water (on the current filter's estimate, `filtered`) only when the
  lateral force wanted exceeds the law's force for the displacement the turn itself makes
  (2 x_c per rad, NominalModel.percussion_offset);
  otherwise, with a flow, it absorbs the crab at the disturbance estimate's rate and settles
  where the hull makes the mean lateral force wanted.
* Crab: the lateral part of the wanted force, relative to the base, is made by yawing the hull
  beta off the flow: side force crab_gain(u_r) beta (hull lift plus the tail force holding the
  Munk moment, NominalModel.crab_gain), beta within what the yaw actuators hold against the
  Munk moment (NominalModel.crab_limit). Below speed_floor the crab gain is sized at it; with
  no current estimated (|c^| <= speed_floor) there is no crab: no flow, no lift.
* In transit (the reference moving) the hull is aimed instead along the velocity through the
  water the law wants (`_transit`), turning at most at turn_rate, and led into the path's turn
  by the sideslip of the steady turn (NominalModel.turn_sideslip: in a turn the hull's lift,
  pointing to the centre, needs the nose inside the velocity); the path's turn rate goes to
  the attitude loop as its rate target (`r_ref`). The autopilot rounds the
  reference path's corners at the tightest steady turn the rudders and the tail hold
  (NominalModel.turn_curvature; reference.RoundedPath) and brakes it to a stop at the end at
  accel_max, so the law is never asked for a turn or a stop the hull cannot make.
* Axial force: the wanted force along the hull (it includes the estimated drag: -M d^).
* Vertical: hovering (flow below the crossover speed u*, NominalModel.crossover_speed) the tail
  pushes vertically, capped at what pitches the hull pitch_max; in flight (above u*) a
  tail force is eaten by the lift of the pitch it makes, so the pitch target makes the vertical
  force instead: the angle of attack -Z / flight_heave_gain(u_r), on top of the flight path
  angle through the water (descending along the hull makes no lift); holding station on the
  current filter's current, from full flight (and held through the blend down to w = 1/2), the
  pitch whose whole steady map (lift, cross-flow drag, the tail force holding it:
  NominalModel.flight_pitch) makes it, so that a steady load (a trim error) is held up to u*
  too. Weight w of flight: 0 below (1 - flight_band) u_c, 1
  above (1 + flight_band) u_c, u_c the speed at which the flight branch at pitch_max makes as
  much vertical force as the hover branch (NominalModel.branch_speed, 0.28 m/s), on the
  current filter's flow: the larger of the flow speed low-passed as the force is (u_r carries
  the alternation's surge jitter) and the current's speed |c^| (the flow at rest over ground,
  without the low-pass's lag or dips); on the force inversion's u_r, which reads high, about
  the linear crossover u* (0.36 m/s) as before. Between the branches a held pitch makes little
  steady force either way (0.3 N at u_c, NominalModel.heave_capacity): no scheduling holds a
  trim error of 1 N in a current of 0.23-0.31 m/s.
"""

from __future__ import annotations

import math

from ..frames import wrap_scalar
from .design import DesignChoices, Gains
from .nominal import NominalModel


class Guidance:
    def __init__(self, model: NominalModel, choices: DesignChoices, gains: Gains):
        self.m, self.c, self.g = model, choices, gains
        self.psi_base = None
        self.psi_ref = 0.0
        self.theta_ref = 0.0
        self.alpha_ref = 0.0               # angle of attack wanted (flight), rad
        self.gamma = 0.0                   # flight path angle through the water, rad
        self.w = 0.0
        self.u_w = 0.0                     # the flow speed the weight and flight pitch see, m/s
        self.transit = False               # the reference is moving (_transit)
        self.flow = False                  # holding station, a current to crab in (step)
        self.r_ref = 0.0                   # yaw rate target (rad/s): the path's turn, in transit
        self.beta_ref = 0.0                # sideslip target (rad): the turn's, in transit
        self.F_filt = None                 # the wanted force, low-passed (step)
        self.u_filt = 0.0                  # the flow speed u_r, low-passed alike (step)
        self.scale = 1.0                   # the bandwidth schedule's factor (design.py)
        self._kappa = model.turn_curvature()
        # below this horizontal force (the drag at speed_floor) its direction is noise
        self._F_floor = abs(model.X_uu) * choices.speed_floor ** 2
        # centred where the flight branch at pitch_max gives as much as the hover branch, on a
        # flow speed from the current filter; on the force inversion's, which reads high, at
        # the linear crossover u* (docs/control.md history 26: u_c measured worse there)
        fb = choices.flight_band
        u_c, u_star = gains.branch_speed, gains.crossover_speed
        self._bands = {True: ((1.0 - fb) * u_c, (1.0 + fb) * u_c),
                       False: ((1.0 - fb) * u_star, (1.0 + fb) * u_star)}
        self.filtered = False              # c^ and u_r are the current filter's (autopilot)
        self.full_map = False              # the pitch target is on the held pitch's whole map
        # a turn at rest by dpsi moves the centre of gravity x_c dpsi away from the side turned
        # to, and leaves about as much again of sway (docs/control.md history 26): the law's
        # force for twice that displacement, per rad of the turn
        self._turn_cost = 2.0 * model.m_axis[1] * gains.k1 * model.percussion_offset

    def flight_weight(self, u_r: float) -> float:
        lo, hi = self._bands[self.filtered]
        return min(1.0, max(0.0, (u_r - lo) / (hi - lo)))

    def moving(self, v_ref) -> bool:
        """Whether the reference moves over ground (horizontally faster than speed_floor): the
        transit guidance, and the flow estimate across the hull only (autopilot.py)."""
        return math.hypot(v_ref[0], v_ref[1]) > self.c.speed_floor

    def turn_rate(self, U: float) -> float:
        """The largest yaw rate of a turn at speed U through the water: U times the tightest
        steady turn the rudders and the tail hold (NominalModel.turn_curvature), rad/s."""
        return max(U, self.c.speed_floor) * self._kappa

    def step(self, F_ned, psi: float, theta: float, v_ref, c_hat, u_r: float,
             dt: float, v_want=None, F_ff=None, r_path: float = 0.0,
             measured_velocity: bool = False) -> tuple:
        """F_ned: force wanted (N, NED); psi, theta: measured attitude; v_ref: reference velocity
        (NED); c_hat: estimated current (NED); u_r: estimated flow speed along the hull (m/s);
        v_want: the velocity over ground the law wants (its virtual
        control); F_ff: the part of F_ned that is
        not the law's correction (disturbance and buoyancy), N, NED; r_path: the reference's
        turn rate over ground (rad/s, `RoundedPath.track_rate`); measured_velocity: the law's
        velocity is a navigation filter's, or the observer's told the hull's side force (both
        sharper than the observer's of the lumped disturbance alone).
        Returns (X, Z): the axial and (hovering) vertical force wanted of the tail, body FRD.
        The attitude targets see the force low-passed at the attitude bandwidth (the hull
        cannot follow faster); with a measured velocity, at the observer's bandwidth omega_o
        if slower: the observer's velocity is that smooth, and one that is not carries the
        hull's own sway into the crab, a yaw-sway loop (docs/control.md history 24)."""
        c, m = self.c, self.m
        was_holding = not self.transit    # (at the last step)
        self.transit = transit = v_want is not None and self.moving(v_ref)
        self.r_ref = self.beta_ref = 0.0
        if transit:
            if was_holding and self.psi_base is not None:
                self.psi_base = self.psi_ref      # (from holding station: the crab carried over)
            return self._transit(F_ned, psi, theta, c_hat, u_r, dt, v_want, F_ff, v_ref, r_path)
        if self.psi_base is None or not was_holding:    # (starting, or from transit)
            self.u_filt = u_r
        if self.psi_base is None:
            self.psi_base = psi
            self.F_filt = list(F_ned)
        # (on the schedule's factor, not the flight yaw factor: measured no better on it,
        # docs/control.md history 39)
        wa = self.scale * (min(self.g.attitude_omega, -self.g.observer_poles[0])
                           if measured_velocity else self.g.attitude_omega)
        ka = dt * wa / (1.0 + dt * wa)
        for i in range(3):
            self.F_filt[i] += ka * (F_ned[i] - self.F_filt[i])
        Fn, Fe, Fd = self.F_filt
        # the direction to lie in: holding station, into the current; in still water (no lift to
        # crab with) along the force wanted, either way along the hull with a reversible
        # propeller: the hull turns toward where it has to push
        vn, ve = -c_hat[0], -c_hat[1]
        aim = flow = self.flow = math.hypot(vn, ve) > c.speed_floor
        if not aim and math.hypot(Fn, Fe) > self._F_floor:
            vn, ve, aim = Fn, Fe, True
            if m.reversible and abs(wrap_scalar(math.atan2(ve, vn) - self.psi_base)) > math.pi / 2:
                vn, ve = -vn, -ve
        if aim:
            # the current estimate lags the current's turns (it is as slow as d^): it only
            # re-aims a base that is far off (facing downstream or abeam; a path corner); in
            # still water only when the lateral force wanted is worth the turn: the turn itself
            # displaces the hull (percussion_offset), so a small lateral error waits
            off = wrap_scalar(math.atan2(ve, vn) - self.psi_base)
            if abs(off) > 2.0 * c.crab_max:
                lateral = abs(Fe * math.cos(self.psi_base) - Fn * math.sin(self.psi_base))
                if flow or not self.filtered or lateral > self.scale ** 2 * self._turn_cost * abs(off):
                    self.psi_base = wrap_scalar(self.psi_base + off)
        # ... and otherwise the base absorbs the crab at the disturbance estimate's rate: it
        # settles where the hull makes the lateral force wanted on average (the flow direction
        # less the mean crab), and the crab is left for the corrections
        # (not in still water: with no flow the crab makes no lift to balance)
        if u_r > c.speed_floor:
            k = dt * self.scale * -self.g.observer_poles[2]
            self.psi_base = wrap_scalar(self.psi_base + k * wrap_scalar(self.psi_ref - self.psi_base))
        sb, cb = math.sin(self.psi_base), math.cos(self.psi_base)
        F_perp = -Fn * sb + Fe * cb
        # (no crab without a current: with no flow to lift in, a crab only turns the hull)
        beta = 0.0
        if flow:
            ur = max(u_r, c.speed_floor)
            bmax = m.crab_limit(ur, self.g.dither_force, c.crab_max)
            beta = max(-bmax, min(bmax, F_perp / m.crab_gain(ur)))
        self.psi_ref = wrap_scalar(self.psi_base + beta)
        # holding station the hull is at rest in a level current: the angle of attack is the
        # pitch (gamma = 0); in transit it is the pitch less the path angle (_transit). On the
        # filter the branch and the flight pitch see the flow low-passed as the force is (u_r
        # carries the alternation's surge jitter, sd 0.08 m/s at 0.2 m/s), or |c^| if larger:
        # the flow at rest, steady; the low-passed speed where the hull moves (history 33, 34)
        self.u_filt += ka * (u_r - self.u_filt)
        u_w = max(self.u_filt, math.hypot(c_hat[0], c_hat[1])) if self.filtered else u_r
        return self._pitch_and_heave(F_ned, self.F_filt, psi, theta, u_r, u_r, 0.0, u_w)

    def _transit(self, F_ned, psi, theta, c_hat, u_r, dt, v_want, F_ff, v_ref, r_path) -> tuple:
        """With the reference moving: aim the hull along the velocity through the water the law
        wants, v_want - c^ (a turn at most at turn_rate: faster, the hull slips and the Munk
        moment wins), its nose led into the path's turn by the turn's sideslip, pitch along its
        path angle plus the angle of attack whose lift carries the steady vertical force F_ff;
        the axial force as wanted. psi_base: the aim, psi_ref: aim plus lead. The turn's
        curvature through the water is taken as the path's turn rate over the speed through the
        water (the equilibrium is the hull's through the water; the path's rate over ground
        stands for the rate of the velocity through the water, a first-order approximation in
        the current), within the tightest the planner allows (a shrunk arc turns faster than
        the hull can: the rate too is held to turn_rate)."""
        c = self.c
        if self.psi_base is None:
            self.psi_base = self.psi_ref = psi
            self.F_filt = list(F_ned)
        wn, we, wd = (v_want[i] - c_hat[i] for i in range(3))
        Uw = math.hypot(wn, we)
        U = max(u_r, Uw)
        r_max = self.turn_rate(U)
        step = r_max * dt
        target = math.atan2(we, wn)
        self.psi_base = wrap_scalar(self.psi_base + max(-step, min(step, wrap_scalar(target - self.psi_base))))
        k_max = self._kappa
        kappa = max(-k_max, min(k_max, r_path / max(Uw, c.speed_floor)))
        self.beta_ref = self.m.turn_sideslip(kappa)
        self.psi_ref = wrap_scalar(self.psi_base - self.beta_ref)
        self.r_ref = max(-r_max, min(r_max, r_path))
        return self._pitch_and_heave(F_ned, F_ff, psi, theta, u_r, U,
                                     math.atan2(-wd, max(Uw, c.speed_floor)), u_r)

    def _pitch_and_heave(self, F_ned, F_lift, psi, theta, u_r, U, gamma, u_w) -> tuple:
        """(X, Z): the axial force and the hovering tail's vertical force (capped, weighted by
        1 - w), body FRD; and the pitch targets: in flight (weight w, on the flow speed u_w) the
        angle of attack whose lift at speed U carries F_lift's body-vertical part (None: none),
        on the path angle gamma through the water: holding station on the filter's current from
        full flight down to w = 1/2, on the held pitch's whole map (NominalModel.flight_pitch;
        the linear gain is negative below u*, which left the steady vertical force of a trim
        error to nothing between (1 + flight_band) u_c and u*), in transit on its linear part."""
        c, m = self.c, self.m
        cp, sp, ct, st = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
        Fn, Fe, Fd = F_ned               # the tail's own forces: unfiltered
        X = Fn * cp * ct + Fe * sp * ct - Fd * st
        Z = Fn * cp * st + Fe * sp * st + Fd * ct
        self.w = w = self.flight_weight(u_w)
        self.u_w = u_w
        self.gamma = gamma
        alpha = 0.0
        gain = m.flight_heave_gain(U)
        # the force the flight pitch is to carry: F_lift's part along body up (-z)
        up = None if F_lift is None else -(F_lift[0] * cp * st + F_lift[1] * sp * st
                                           + F_lift[2] * ct)
        # (entered in full flight, held down to the band's centre u_c, w = 1/2, below which
        # the hover branch is the stronger: a dip of the flow below the band's top otherwise
        # dropped the pitch target to none, the linear flight gain being negative below u*:
        # 13-36 % of the control periods at 0.35 m/s ahead, seeds 1-8; held down to w = 0 it
        # stayed on in a flow that hovers, 0.2 m/s astern; history 37, 38)
        self.full_map = ((w >= 1.0 or (self.full_map and w > 0.5)) and self.filtered
                         and not self.transit and up is not None)
        if self.full_map:                  # (on the mean flow too: a map of u_r jitters)
            alpha = m.flight_pitch(up, u_w)
        # (below u* a held pitch makes force the other way: no angle of attack asked for)
        elif w > 0.0 and gain > 0 and up is not None:
            alpha = up / gain
        theta_f = max(-c.pitch_max, min(c.pitch_max, gamma + alpha))
        self.alpha_ref = w * (theta_f - gamma)
        self.theta_ref = w * theta_f
        cap = self.g.hover_heave_max
        return X, (1.0 - w) * max(-cap, min(cap, Z))
