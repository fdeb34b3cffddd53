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
   At low speed the pitch target is 0 (the hydrostatic righting moment, 5.9 N m/rad for REMUS,
   holds the hull level). With way on (weight `w` below) the targets come from the wanted
   velocity instead (see "With way on").
   Station keeping (no way on, weight w = 0 below) splits the heading into two parts that
   must not both answer the lateral demand:
   - the base heading psi_base is the flow direction. It is estimated as the heading the crab
     works around: it absorbs the crab angle slowly (`base_tau`), so on average the crab is zero
     and the hull lies in the flow, whatever the current's direction. It weathervanes toward the
     persistent push only when that push is more than `vane_deadband` off the base (the hull
     faces the wrong way, e.g. downstream at the start). Why not always weathervane: the
     persistent push into a 0.2 m/s current is its drag, 1.62 * 0.2^2 = 0.065 N, so a mean
     lateral demand of a few hundredths of a newton turned the base by tens of degrees; a hull
     that far off the flow makes a side force of a newton or more (the crab gain below), so the
     base became a second, very high-gain lateral integrator in parallel with the crab: slow
     lateral swings of half a metre, and a lateral loop that could not be made softer (softening
     the crab left more of the lateral demand to the base). With way on (w -> 1) both are
     faded out: the hull must turn toward its path.
   - the crab is the lateral loop itself, sized at `crab_gain_scale` times the modelled side
     force per rad. The law's lateral stiffness (0.256 * 66 kg = 17 N/m) asks for more than the
     crab can give (about 1 N at 0.2 m/s) beyond a few centimetres, so the crab angle swung
     bang-bang between its limits (+-30 deg heading limit cycle, rudders and yaw thrust hard
     over, whose tail force first pushes the wrong way). Sizing the crab for twice the force
     halves the lateral gain through the hull, keeps it out of saturation, and the heading loop
     can follow it.
2. Attitude moments: PD on the measured attitude and rate toward the targets (plus the
   hydrostatic pitch moment fed forward); roll is left to the righting moment (CG below CB).
3. Fins first. Rudders and stern planes give N = N_uudr u_r^2 dr, M = M_uuds u_r^2 ds; they act
   on the speed through the water u_r, which for a vehicle holding station in a current is the
   current speed, not the (near-zero) ground speed. u_r is estimated without a flow sensor from
   the propulsion balance: on average the axial thrust T cos(a) cos(b) (signed: braking counts
   negative) equals the drag |X_uu| u_r^2, so u_r_hat = max(|u_hat|, sqrt(|<T_axial>| / |X_uu|)).
   The low-pass is slow (`speed_tau`, 20 s): the axial thrust also carries the x loop's
   corrections and the yaw thrust's axial part, which average out only over tens of seconds
   (station keeping in a 0.2 m/s current, seed 1: with 3 s u_r_hat swung 0.01-0.86 m/s
   within seconds, and the crab gain, which goes with u_r^2, with it; with 20 s it stays in
   0.23-0.47. It still reads high, about 0.32 on average: the thrust balances the crab's
   induced and cross-flow drag as well as the axial drag.)
   (The low-passed |T| over-estimates it badly in station keeping: there the thrust swings both
   ways around a mean of a few hundredths of a newton, and u_r_hat came out 0.4-0.6 m/s in a
   0.2 m/s current, so crab angles and fin angles were sized 4-9x too small.)
4. The thrust vector makes the rest. The thruster is azimuthing (gimbal yaw turns continuously,
   pitch +-90 deg: any direction), so the force at the tail can be chosen freely,
       f = (X, Y, Z) = (axial force wanted,  -N_rest / l,  (1 - w) Zb + w M_rest / l),
   with N = -l Y and M = l Z the moments it makes about the CB. The lateral part is there for
   the yaw moment (the only yaw authority at low speed, where the Munk moment makes the hull
   turn broadside to the flow); the vertical part is the vertical force itself at low speed
   (w = 0: the righting moment, 5.9 N m/rad, keeps the hull level against the moment l Z that
   comes with it, so Z is capped at what pitches the hull heave_pitch_max; pitching the hull
   instead would first push the wrong way; in a current Z is also reduced by the hull lift the
   pitch it makes costs, `heave_lift_comp`: see allocate) and the pitch
   moment the stern planes cannot make with way on (w = 1), where the pitched hull carries
   the vertical force. w = clip((u_way - way_speed_lo) / (way_speed_hi - way_speed_lo), 0, 1),
   u_way the estimated horizontal speed over ground (not u_r: the thrust balance behind u_r
   fails while the thrust makes vertical force, and in a turn the surge drops with the slip).
5. Thrust along where the thruster points. The gimbal slews at most gimbal_rate_max, so the
   thrust is f's projection on the direction the gimbal will have reached this period
   (never negative for a one-way propeller): while the gimbal swings round, the thruster does
   not push the wrong way. The yaw target is taken modulo 2 pi nearest to where the gimbal is.

With way on
-----------
The hull goes where it points, and the Munk moment (~24 u^2 N m/rad, more than the hydrostatic
righting) turns it away from the flow. So (w-weighted, blended into the low-speed targets):
* heading and pitch targets are the direction of the velocity the law wants, v_want = v_hat +
  path_tau * u_law (path_tau = 1/k2: the backstepping's virtual velocity v_ref + alpha1), plus
  the reference's velocity change path_lead ahead (turns start before a corner). The heading
  is crabbed against the drift seen across the hull. (The force's elevation atan2(-Fd, Fh)
  asked for the full pitch limit at 0.1-0.3 m of depth error and porpoised +-45 deg.)
* the axial force asks for the wanted speed |v_want| (within the law's acceleration limit),
  not the force's projection on the hull, which brakes in a turn;
* attitude stiffness grows with munk_comp times the Munk stiffness, and pitch gets extra
  damping pitch_kd_way.

All inputs are measurements or estimates (attitude, rate, estimated surge speed) or what the
controller itself commanded; no true state and no current is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..frames import wrap_scalar


def _f(default, doc: str, unit: str, **schema):
    """A dataclass field with its scenario documentation (read by the scenario schema)."""
    return field(default=default, metadata={"doc": doc, "unit": unit, **schema})


@dataclass
class AllocationGains:
    heading_kp: float = _f(12.0, "heading PD: yaw moment per rad of heading error", "N m/rad",
                           min=0.0)
    heading_kd: float = _f(16.0, "heading PD: yaw moment per rad/s of yaw rate", "N m s/rad",
                           min=0.0)
    pitch_kp: float = _f(4.0, "pitch PD: pitch moment per rad of pitch error", "N m/rad",
                         min=0.0)
    pitch_kd: float = _f(4.0, "pitch PD: pitch moment per rad/s of pitch rate", "N m s/rad",
                         min=0.0)
    pitch_max: float = _f(0.4, "largest pitch target (with way on)", "rad", min=0.0, max=1.5)
    force_deadband: float = _f(0.03, "below this slowly low-passed horizontal force the base "
                               "heading is held", "N", min=0.0)
    target_tau: float = _f(2.0, "low-pass time constant of the force that sets the crab angle "
                           "and the pitch target", "s", min=0.0)
    end_tau: float = _f(30.0, "low-pass time constant of the force that sets the base heading "
                        "(the persistent push: into the current)", "s", min=0.0)
    base_rate_max: float = _f(0.05, "largest rate at which the base heading follows the persistent "
                              "push", "rad/s", min=0.0)
    crab_max: float = _f(0.5, "largest crab angle (yaw offset from the base heading) used for "
                         "lateral corrections", "rad", min=0.0, max=1.5)
    crab_speed_min: float = _f(0.1, "speed through the water assumed at least when sizing the crab "
                               "angle (side force per rad grows with u_r^2)", "m/s", min=0.01)
    yaw_rate_max: float = _f(0.3, "largest yaw rate the heading loop asks for", "rad/s", min=0.0)
    fin_speed_min: float = _f(0.05, "below this estimated speed through the water the fins are "
                              "left at zero", "m/s", min=0.0)
    way_speed_lo: float = _f(0.4, "estimated horizontal speed over ground below which gimbal pitch "
                             "makes the vertical force directly and the pitch target is 0 (w = 0)",
                             "m/s", min=0.0)
    way_speed_hi: float = _f(0.7, "estimated horizontal speed over ground above which gimbal pitch "
                             "makes pitch moment and the hull is aimed along its path (w = 1)",
                             "m/s", min=0.0)
    heave_pitch_max: float = _f(0.2, "without way on, the tail's vertical force is limited to what "
                                "pitches the hull at most this much against the righting moment "
                                "(w = 0; faded out with way on)", "rad", min=0.0, max=1.5)
    heave_lift_comp: float = _f(1.0, "without way on, the tail's vertical force is reduced by this "
                                "multiple of the hull lift (Z_uw u_r^2 theta, in magnitude) that "
                                "the pitch it causes makes against it (0: off)", "1", min=0.0)
    speed_tau: float = _f(20.0, "low-pass time constant of the thrust used to estimate the "
                          "speed through the water", "s", min=0.0)
    base_tau: float = _f(60.0, "time constant at which the base heading absorbs the crab angle "
                         "without way on (0: never)", "s", min=0.0)
    vane_deadband: float = _f(1.5, "without way on, the base heading weathervanes only toward a "
                              "persistent push more than this off it (faded out with way on)",
                              "rad", min=0.0, max=3.1416)
    crab_gain_scale: float = _f(2.0, "the crab angle is sized for this multiple of the modelled "
                                "side force per rad (> 1: a softer lateral loop)", "1", min=0.01)
    path_tau: float = _f(0.75, "with way on the hull points along the velocity wanted this long "
                         "ahead, estimated velocity + path_tau * the law's acceleration (1/k2 of "
                         "the backstepping law: its virtual velocity v_ref + alpha1)", "s",
                         min=0.0)
    path_lead: float = _f(3.0, "with way on the hull steers for the reference velocity this far "
                          "ahead (a 90 deg corner takes ~5 s at yaw_rate_max)", "s", min=0.0)
    drift_tau: float = _f(10.0, "with way on, low-pass time constant of the drift (estimated "
                          "velocity across the hull) the heading is crabbed against", "s", min=0.0)
    drift_rate_max: float = _f(0.05, "the drift is not updated at a larger yaw rate (the hull "
                               "slips in a turn)", "rad/s", min=0.0)
    pitch_kd_way: float = _f(4.0, "pitch damping added with way on (times the way-on weight w): the "
                             "stiffer way-on pitch loop rang at ~1.5 rad/s with pitch_kd alone, "
                             "the gimbal slewing end to end", "N m s/rad", min=0.0)
    munk_comp: float = _f(1.5, "with way on, attitude stiffness added per unit of the "
                          "destabilising Munk stiffness w |M_uw| u^2 (pitch), w |N_uv| u^2 (yaw)",
                          "1", min=0.0)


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
        self.mass_x = params["m"] - params["X_udot"]   # kg: surge inertia incl. added mass
        # side force per rad of crab per (m/s)^2: hull lift plus the tail force holding Munk
        self.crab_coef = abs(params["Y_uv"]) + abs(params["N_uv"]) / self.lever
        self.psi_base = None
        self.gimbal_lim = (params["gimbal_yaw_max"], params["gimbal_pitch_max"])
        self.gimbal_sp = [0.0, 0.0]             # where the gimbal servos are headed (predicted)
        self.psi_ref = None
        self.theta_ref = 0.0
        self.F_filt = None                      # low-passed commanded force (NED)
        self.F_slow = None                      # ... low-passed more slowly (horizontal)
        self.T_filt = 0.0                       # low-passed applied thrust (N)
        self.u_r = 0.0                          # last estimate of the speed through the water
        self.way = 0.0                          # last way-on weight w
        self.drift_ne = [0.0, 0.0]              # drift seen with way on (m/s, north, east)

    def reset(self, psi0: float) -> None:
        self.psi_ref, self.theta_ref = float(psi0), 0.0

    def applied(self, thrust: float, dt: float) -> None:
        """Tell the allocation the thrust actually commanded this period (after gating). Its
        signed component along the hull (where the gimbal points) balances the drag on average,
        so that component's low-pass gives the speed-through-water estimate."""
        k = dt / (self.g.speed_tau + dt)
        a, b = self.gimbal_sp
        self.T_filt += k * (thrust * math.cos(a) * math.cos(b) - self.T_filt)

    def allocate(self, F_ned, attitude, rate, u_hat: float, dt: float, v_want=None,
                 a_max: float = math.inf, v_hat=None) -> ActuatorCommand:
        """F_ned: wanted force (N, NED); attitude (phi, theta, psi); rate (p, q, r) body;
        u_hat: estimated surge speed over ground (m/s);
        v_want: the velocity (NED, m/s) the control law steers to, path_tau ahead (see
        `path_tau`), which with way on sets the hull's direction and the speed (without it the
        force's direction does); a_max: the law's acceleration limit (m/s^2); v_hat: estimated
        velocity over ground (NED, m/s), whose course against the heading is the drift."""
        phi, theta, psi = (float(a) for a in attitude)
        qr, rr = float(rate[1]), float(rate[2])
        Fn, Fe, Fd = (float(f) for f in F_ned)
        if v_hat is not None:
            v_hat = [float(v) for v in v_hat]
        if self.psi_ref is None:
            self.reset(psi)
        cp, sp, ct, st = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
        # body-frame force (roll neglected: it stays small, CG below CB)
        Xb = Fn * cp * ct + Fe * sp * ct - Fd * st
        Zb = Fn * cp * st + Fe * sp * st + Fd * ct
        u_r, u_way, w = self._speeds(u_hat, v_hat)
        fx_way = self._targets(Fn, Fe, Fd, Xb, psi, rr, u_r, u_way, w, dt, v_want, a_max, v_hat)
        dr, ds, N_rest, M_rest = self._moments_and_fins(theta, qr, rr, psi, u_r, u_way, w)
        # 4. the force wanted at the tail (body FRD): axial, lateral for yaw, vertical. At low
        # speed the tail's vertical force also pitches the hull by l Z / (z_g W) (no fin or other
        # moment holds it): capped so that pitch stays within heave_pitch_max (at 5 N, half of
        # what a depth change asks, the hull stood at 40-60 deg and the thrust pointed everywhere
        # but down)
        Z_lo = _clip(Zb, self.restoring_pitch * math.sin(self.g.heave_pitch_max) / self.lever)
        # ... and in a current, reduced by the hull lift its pitch costs: a tail force pushing
        # down pitches the nose up, and the hull lifts up by |Z_uw| u_r^2 theta (cross-flow
        # drag adds more); the Munk moment softens the pitch, so around 0.3-0.36 m/s the lift
        # eats all of the tail force. Pushing on past that pitched the hull further the wrong way
        # (station keeping at 0.3 m/s: tail at its cap upward, stern planes saturated, pitch
        # -0.2..-0.3 rad, the vehicle sinking 1 m). Only the pitch the force itself makes counts.
        if self.g.heave_lift_comp > 0:
            pitch_made = max(0.0, theta if Z_lo > 0 else -theta)
            lift = self.g.heave_lift_comp * abs(self.p["Z_uw"]) * self.u_r * self.u_r * pitch_made
            Z_lo = math.copysign(max(0.0, abs(Z_lo) - lift), Z_lo)
        fx = (1.0 - w) * Xb + w * fx_way
        fy = -N_rest / self.lever
        fz = (1.0 - w) * Z_lo + w * (M_rest / self.lever)
        T, a_t, b_t = self._thrust_vector(fx, fy, fz, dt)
        return ActuatorCommand(T, a_t, b_t, (dr, dr, ds, ds))

    def _speeds(self, u_hat: float, v_hat) -> tuple[float, float, float]:
        """(u_r, u_way, w): the speed through the water (fins, crab), the speed over ground that
        judges way on, and the way-on weight."""
        g = self.g
        u_r = max(abs(u_hat), math.sqrt(abs(self.T_filt) / self.drag))
        # way on is judged on the estimated surge over ground: the thrust balance behind u_r
        # fails when the thrust is busy making vertical or lateral force (depth change on the
        # spot: u_r came out 0.5-1 m/s at 0.05 m/s true, and the hull pitched 20 deg at rest);
        # on the horizontal speed, not the surge, where the velocity is at hand: in a turn the
        # hull slips, the surge dropped below way_speed_lo and the turn fell into low-speed
        # steering half-way round
        u_way = max(0.0, float(u_hat))
        if v_hat is not None:
            u_way = max(u_way, math.hypot(v_hat[0], v_hat[1]))
        w = min(1.0, max(0.0, (u_way - g.way_speed_lo) / (g.way_speed_hi - g.way_speed_lo)))
        self.u_r, self.way = u_r, w
        return u_r, u_way, w

    def _targets(self, Fn, Fe, Fd, Xb, psi, rr, u_r, u_way, w, dt, v_want, a_max, v_hat) -> float:
        """1. Set psi_ref and theta_ref; return the axial force wanted with way on."""
        g = self.g
        # heading target = base + crab. The base faces the persistent push (slow filter): in a
        # current, into the flow. Lateral corrections do not turn the hull toward them (a
        # lateral force of a few tenths of a newton against 0.07 N of drag would put it
        # broadside to the flow); they yaw it a little, by the crab angle whose side force
        # is the one wanted: hull lift Y_uv u_r^2 beta plus the tail force that holds the
        # Munk moment N_uv u_r^2 beta, both toward the nose side (ferry gliding).
        if self.F_filt is None:      # start from nothing: the first forces are transients
            self.F_filt = [0.0, 0.0, 0.0]
            self.F_slow = [0.0, 0.0]
            self.psi_base = psi
        k = dt / (g.target_tau + dt)
        self.F_filt = [f + k * (x - f) for f, x in zip(self.F_filt, (Fn, Fe, Fd))]
        k = dt / (g.end_tau + dt)
        self.F_slow = [f + k * (x - f) for f, x in zip(self.F_slow, (Fn, Fe))]
        if math.hypot(*self.F_slow) > g.force_deadband:   # weathervane, at most base_rate_max
            turn = wrap_scalar(math.atan2(self.F_slow[1], self.F_slow[0]) - self.psi_base)
            dead = g.vane_deadband * (1.0 - w)
            turn = math.copysign(max(0.0, abs(turn) - dead), turn)
            self.psi_base += _clip(turn, g.base_rate_max * dt)
        if g.base_tau > 0:           # the base absorbs the crab: it settles on the flow direction
            crab = wrap_scalar(self.psi_ref - self.psi_base)
            self.psi_base += (1.0 - w) * dt / (g.base_tau + dt) * crab
        fx_way = Xb
        Gn, Ge, Gd = self.F_filt
        Gh = math.hypot(Gn, Ge)
        F_perp = -Gn * math.sin(self.psi_base) + Ge * math.cos(self.psi_base)
        crab_gain = g.crab_gain_scale * self.crab_coef * max(u_r, g.crab_speed_min) ** 2  # N/rad
        self.psi_ref = self.psi_base + _clip(F_perp / crab_gain, g.crab_max)
        theta_f = math.atan2(-Gd, Gh) if math.hypot(Gh, Gd) > g.force_deadband else 0.0
        if v_want is not None and w > 0.0:
            # With way on the hull goes where it points: aim it along the velocity the law
            # wants. (The force's elevation atan2(Fd, Fh) asked for the full pitch limit at
            # 0.1-0.3 m of depth error: an outer loop far too stiff for the pitch dynamics,
            # which porpoised.)
            vw = [float(v) for v in v_want]
            vh = math.hypot(vw[0], vw[1])
            theta_f = math.atan2(-vw[2], vh)
            # ... and pushes for the wanted speed along the hull, not for the force's
            # projection on it: in a turn the projection brakes (at a 90 deg corner the force
            # is all across), the vehicle fell below way_speed_lo before the turn was done,
            # dropped into low-speed steering and stopped.
            dv = (math.hypot(vh, vw[2]) - u_way) / max(g.path_tau, dt)
            fx_way = self.mass_x * max(-a_max, min(a_max, dv))
            if vh > 1e-3:
                # The hull heads where the wanted velocity over ground minus the drift is: in a
                # cross current the heading is crabbed into it. The drift (the current, as far
                # as it is seen) is the estimated velocity across the hull, low-passed in the
                # earth frame along the hull's starboard axis only (sideslip through the water
                # is ~0 in straight flight; along the hull it cannot be told from speed), and
                # not while turning (the hull slips in a turn); after a corner the component
                # seen on the old leg holds.
                if v_hat is not None and abs(rr) < g.drift_rate_max:
                    n_e, n_n = math.cos(psi), -math.sin(psi)      # starboard axis (E, N)
                    slip = (v_hat[0] - self.drift_ne[0]) * n_n + (v_hat[1] - self.drift_ne[1]) * n_e
                    k = w * dt / (g.drift_tau + dt) * slip
                    self.drift_ne = [self.drift_ne[0] + k * n_n, self.drift_ne[1] + k * n_e]
                psi_way = math.atan2(vw[1] - self.drift_ne[1], vw[0] - self.drift_ne[0])
                self.psi_base += w * wrap_scalar(psi_way - self.psi_base)
                self.psi_ref += w * wrap_scalar(psi_way - self.psi_ref)
        self.theta_ref = w * max(-g.pitch_max, min(g.pitch_max, theta_f))
        return fx_way

    def _moments_and_fins(self, theta, qr, rr, psi, u_r, u_way, w) -> tuple:
        """2.-3. (rudder, stern plane, yaw and pitch moment left for the tail)."""
        p, g = self.p, self.g
        # Attitude moments (body FRD): N about z (yaw), M about y (pitch). Heading: a yaw rate
        # toward the target, limited to yaw_rate_max (the moment at hand is small: a saturated
        # PD would overshoot), then a rate loop.
        # With way on the Munk moment (M_uw u w, N_uv u v) turns the hull away from the flow
        # with a stiffness of ~24 u^2 N m/rad (11.8 at 0.7 m/s: more than the hydrostatic
        # 5.9 plus pitch_kp): the attitude stiffness grows with u^2 to stay ahead of it.
        # (With way on only: at station keeping the extra heading stiffness on a noisy ground
        # speed cost 0.1 m of rms.)
        uw2 = w * u_way * u_way
        kp_psi = g.heading_kp + g.munk_comp * abs(p["N_uv"]) * uw2
        kp_theta = g.pitch_kp + g.munk_comp * abs(p["M_uw"]) * uw2
        r_ref = 0.0
        if g.heading_kd > 0:
            r_ref = kp_psi / g.heading_kd * wrap_scalar(self.psi_ref - psi)
            r_ref = max(-g.yaw_rate_max, min(g.yaw_rate_max, r_ref))
        N_d = g.heading_kd * (r_ref - rr)
        M_d = (kp_theta * (self.theta_ref - theta) - (g.pitch_kd + w * g.pitch_kd_way) * qr
               + self.restoring_pitch * math.sin(self.theta_ref))
        # fins first, on the speed through the water
        uu = u_r * u_r
        fin_max = p["fin_max"]
        if u_r > g.fin_speed_min:
            dr = _clip(N_d / (p["N_uudr"] * uu), fin_max)
            ds = _clip(M_d / (p["M_uuds"] * uu), fin_max)
        else:
            dr = ds = 0.0
        return dr, ds, N_d - p["N_uudr"] * uu * dr, M_d - p["M_uuds"] * uu * ds

    def _thrust_vector(self, fx: float, fy: float, fz: float, dt: float) -> tuple:
        """5. (thrust, gimbal yaw, gimbal pitch) for the tail force (fx, fy, fz), body FRD."""
        p = self.p
        F = math.sqrt(fx * fx + fy * fy + fz * fz)
        sp = self.gimbal_sp
        if F > 1e-9:
            a_t = math.atan2(fy, fx)
            b_t = math.asin(max(-1.0, min(1.0, -fz / F)))
            # nearest equivalent yaw angle: a full turn away points the same way; with a
            # reversible propeller half a turn away with the pitch mirrored points the opposite
            # way and pushes the same with reversed thrust (the sign of T below follows), so a
            # force that changes sides needs a thrust reversal, not a half-turn of the gimbal
            period = math.pi if self.reversible else 2 * math.pi
            n = round((sp[0] - a_t) / period)
            a_t += period * n
            if n % 2 and self.reversible:
                b_t = -b_t
            lim = self.gimbal_lim[0]
            if abs(a_t) > lim:       # a limited yaw gimbal goes the other way round, or stops
                other = a_t - math.copysign(period, a_t)
                if abs(other) <= lim and self.reversible:
                    b_t = -b_t
                a_t = other if abs(other) <= lim else _clip(a_t, lim)
            b_t = _clip(b_t, self.gimbal_lim[1])
        else:
            a_t, b_t = sp
        # where the gimbal will be after this period's slew, and the thrust along it
        step = p["gimbal_rate_max"] * dt
        for k, target in enumerate((a_t, b_t)):
            sp[k] += max(-step, min(step, target - sp[k]))
        a, b = sp
        T = (fx * math.cos(a) * math.cos(b) + fy * math.sin(a) * math.cos(b) - fz * math.sin(b))
        return max(p["thrust_min"], min(p["thrust_max"], T)), a_t, b_t


def _clip(x: float, lim: float) -> float:
    return max(-lim, min(lim, x))
