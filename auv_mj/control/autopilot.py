"""The paper's method on the vehicle (NOTES.md, "From the example to the vehicle"), in stages.

Per control period, on sensor readings only (never the true state), with the controller's own
nominal model (nominal.py; `controller.model.<name>` overrides the table for it alone):

1. estimation (estimation.py): per NED axis the high-gain observer extended by the lumped
   disturbance: position, velocity and disturbance acceleration d^ from the fixes and the
   acceleration the thruster applies. The hydrodynamic force M d^ gives, through the nominal
   drag and lift, the flow relative to the hull and the current c^ (NominalModel.flow_from_force).
   On fixes whose data sheet the controller has (the ideal suite), or on the DVL's velocity
   over ground (the realistic suite), the current filter (CurrentFilter: those measurements
   through the nominal hull) gives the current across the hull at
   which, holding station, the observer is told the hull's side force as if it were thrust
   (Khalil and Praly's nominal model in the extended-state observer): d^ then holds only what
   the model leaves out; in flight (transit, or holding station on the filter's flow speed) it
   is told the lift of the angle of attack the guidance holds, its vertical actuator, and
   holding station in flight, across the hull, the lateral force the law asked of the crab;
2. position law per axis (the paper): backstepping u = -(k1 l1^ + k2 l2^) on l1^ = p^ - p_ref,
   l2^ = v^ - v_ref, gated by the probability gain (eqs. 29-31: one Bernoulli xi for the one
   thruster; thrust exactly 0 when xi = 0 and K0 = 0), or continuous (xi = 1), or the PID
   baseline on the same estimates; the force wanted is M_e (u + a_ref - d^) plus the
   feed-forward of the net buoyancy (M_e = R diag(m_axis) R^T, the nominal inertia);
3. guidance (guidance.py): heading and pitch targets, axial and vertical tail force;
4. attitude (attitude.py): yaw and pitch moments;
5. allocation (allocation.py): fins, thrust and tilt within the thruster's limits.

Before the position is known (the realistic suite's navigation filter acquiring its first
fixes), `hold` keeps the heading along the reference, level pitch and the reference's speed.

The observer is fed what the thruster will apply over the period (thrust lag, slew, limits,
gating: the nominal actuator model) and the told side force, so saturation and gating do not
wind it up. The fins stay
active when xi = 0 (they cost next to no energy and are not the actuator the paper gates).
Every gain comes from design.py.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..frames import body_to_ned, rot, rot_t
from ..reference import Path, RoundedPath
from .allocation import ActuatorCommand, TailAllocation
from .attitude import AttitudeControl
from .design import DesignChoices, bandwidth_scale, derive
from .estimation import CurrentFilter, ExtendedObserver, FlowEstimate
from .guidance import Guidance
from .nominal import NominalModel
from .probability_gain import ConstantP, PiecewiseLinearP, ProbabilityGain, RandomUniformP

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
    rate: float = _f(20.0, "control rate (control period 1/rate)", "Hz", min=0.1, max=1000.0)
    Cf: float = _f(0.1, "growth bound of f for the synthesis of b1, b2 (eq. 11)", "1", min=0.0)
    Cg: float = _f(0.1, "growth bound of g for the synthesis of b1, b2 (eq. 11)", "1", min=0.0)
    beta: float = _f(1.0, "1: eq. 26; >= 2: inverse-optimal law of eq. 32", "1", min=1.0)
    K0: float = _f(0.0, "probability gain u = (K0 + xi Ku) u_bs: constant part", "1")
    Ku: float = _f(1.0, "probability gain u = (K0 + xi Ku) u_bs: gated part", "1")
    P: float = _f(0.7, "Prob{xi = 1} (constant; used unless P_schedule or P_range is set)", "1",
                  min=0.0, max=1.0)
    P_schedule: list = _f(None, "[[t, P], ...]: P(t) piecewise linear (empty: constant P)",
                          "s, 1", factory=list, kind="rows", length=2)
    P_range: list = _f(None, "[P1, P2]: P drawn uniformly per control period (empty: constant P)",
                       "1", factory=list)
    design: DesignChoices = _f(None, "design choices ([controller.design]; design.py)",
                               factory=DesignChoices)


@dataclass
class ControlOutput:
    command: ActuatorCommand
    xi: float
    P: float
    estimate: np.ndarray               # (6,) x^, y^, z^, vx^, vy^, vz^ (NED)
    accel_cmd: np.ndarray              # (3,) m/s^2
    saturated: bool


class Autopilot:
    def __init__(self, model: NominalModel, config: AutopilotConfig, reference,
                 rng: np.random.Generator, fixes: dict | None = None):
        """`fixes`: the rate (Hz) and noise (m) of the position and depth fixes as specified
        ({"position": (rate, noise), "depth": ...}): the observer is matched to their noise
        (design.fix_scale); None: the reference fixes. {"velocity": (rate, noise floor, noise
        per speed)} alone (the realistic suite's DVL): the current filter on its readings
        (`readings["velocity"]`, body FRD over ground), the observer at the reference fixes."""
        if config.kind not in KINDS:
            raise ValueError(f"controller kind must be one of {KINDS}, got {config.kind!r}")
        if not isinstance(model, NominalModel):
            raise TypeError("Autopilot needs the controller's NominalModel (never the plant's "
                            "parameters)")
        c = self.config = config
        self.model = model
        self.reference = reference
        self.period = 1.0 / c.rate
        self.gains = g = derive(model, c.design, c.Cf, c.Cg, c.beta, fixes)
        # a path's corners rounded at the tightest turn the hull holds, and its end reached at
        # the braking the law may ask for (guidance.py)
        if isinstance(reference, Path) and len(reference.points) > 1 and reference.speed > 0:
            self.reference = RoundedPath(reference, 1.0 / model.turn_curvature(), g.accel_max)
        # the path's turn rate (guidance, attitude); a set-point has none
        self._track_rate = getattr(self.reference, "track_rate", None)
        wo, _, wd = g.observer_poles
        wz, _, wdz = g.depth_observer_poles
        self.observer = ExtendedObserver(-wo, -wd, (-wz, -wdz))
        self.flow_estimate = FlowEstimate(model, -wd, (-wo, -wo, -wd))
        # the current through the nominal hull, for the observer's model and the guidance: from
        # the ideal fixes, whose data sheet the controller has, or on the realistic suite (whose
        # law runs on the navigation filter) from the DVL's velocity over ground, white and of a
        # stated noise where the filtered position and velocity are neither
        self.current_filter = None
        self._dvl = None                  # the DVL's noise floor (m/s) and per speed (1)
        if fixes is not None and fixes.get("position") is not None:
            self.current_filter = CurrentFilter(model, g.current_q_v, g.current_q_c,
                                                fixes["position"][1] ** 2)
        elif fixes is not None and fixes.get("velocity") is not None:
            self._dvl = tuple(fixes["velocity"][1:3])
            self.current_filter = CurrentFilter(model, g.current_q_v, g.current_q_c, None)
        # without a velocity for longer than the disturbance estimate's time constant (the DVL
        # off bottom lock), the current is the force inversion's again
        self._cf_stale = -1.0 / g.observer_poles[2]
        self._cf_seen = -math.inf         # time of the DVL's last velocity used
        self._cf_input = ([0.0, 0.0], 0.0, 0.0, 0.0)   # thrust accel (N, E), psi, r, rudder
        self._side_told = 0.0             # the hull's side force told to the observer, N body y
        self.guidance = Guidance(model, c.design, g)
        self.attitude = AttitudeControl(model, c.design, g)
        self.alloc = TailAllocation(model, g, c.design.speed_floor)
        self.gate = None
        if c.kind == "probability_gain":
            if c.P_schedule:
                sched = PiecewiseLinearP(*zip(*c.P_schedule))
            elif c.P_range:
                sched = RandomUniformP(*c.P_range)
            else:
                sched = ConstantP(c.P)
            self.gate = ProbabilityGain(c.K0, c.Ku, sched, self.period, rng, xi_shape=())
        self._m = model.m_axis
        # the thruster's lag, mirrored to predict what it will apply (for the observer)
        self._thrust_decay = math.exp(-self.period / model.thrust_tau)
        self._thrust_mean = model.thrust_tau / self.period * (1.0 - self._thrust_decay)
        self.thrust_state = 0.0           # predicted thrust (after the lag) at the period's start
        self.a_applied = [0.0, 0.0, 0.0]  # acceleration applied over the last period (NED)
        self.pid_integral = [0.0, 0.0, 0.0]
        self.u_r = 0.0                    # estimated flow speed along the hull (read-out)
        self._fins = (0.0, 0.0)           # the last mean rudder and stern plane commanded, rad
        self._told_lift = 0.0             # the lift told to the observer as thrust, N body z
        self.scale = 1.0                  # the bandwidth schedule's factor (read-out; design.py)
        self._stamps = {}
        self._t = None
        self._psi_hold = None             # the heading held before the position is known (hold)
        self.n_steps = 0
        self.n_saturated = 0

    def design_record(self) -> dict:
        """gains.json: every derived gain, the design choices and the nominal model."""
        return {**self.gains.to_json(), "design_choices": dataclasses.asdict(self.config.design),
                "nominal_model": dataclasses.asdict(self.model), "kind": self.config.kind,
                "control_rate_Hz": self.config.rate}

    def _fresh(self, name: str, stamps, t: float) -> bool:
        s = t if stamps is None else stamps.get(name)
        if s is None or self._stamps.get(name) == s:
            return False
        self._stamps[name] = s
        return True

    def hold(self, t: float, readings: dict) -> ActuatorCommand | None:
        """Before the position is known (`step` returns None: the navigation filter still
        acquiring its first fixes), attitude only: the heading along the reference's velocity
        (at rest: the first heading read), level pitch and the thrust for the nominal drag at
        the reference's speed, through the attitude loop and the allocation. Without it the
        tail and fins idle and a hull launched with way on yaws away (the Munk moment) and
        stops. None once `step` has run, or until attitude and rates are read."""
        att, rate = readings.get("attitude"), readings.get("angular_rate")
        if self._t is not None or att is None or rate is None:
            return None
        v_ref = self.reference(t)[1]
        U = math.hypot(float(v_ref[0]), float(v_ref[1]))
        if self.guidance.moving(v_ref):
            self._psi_hold = math.atan2(float(v_ref[1]), float(v_ref[0]))
        elif self._psi_hold is None:
            self._psi_hold = float(att[2])
        N, M = self.attitude.step(self._psi_hold, 0.0, float(att[2]), float(att[1]),
                                  float(rate[1]), float(rate[2]), U)   # (the PD pair)
        cmd = self.alloc.allocate(abs(self.model.X_uu) * U * U, 0.0, N, M, U,
                                  self.guidance.flight_weight(U), self.period)
        self._fins = (cmd.fins[0], cmd.fins[2])
        return cmd

    def step(self, t: float, readings: dict, stamps: dict | None = None,
             nav: tuple | None = None) -> ControlOutput | None:
        """One control period at time t. `stamps`: the time of each channel's latest sample (a
        fix is used once, when it is new; None: every reading counts as new). `nav`: (position,
        velocity) NED from a navigation filter for the law in place of the observer's (either
        None: the observer's). Returns None until every sensor has reported once."""
        pos_xy, depth = readings["position"], readings["depth"]
        att, rate = readings["attitude"], readings["angular_rate"]
        if pos_xy is None or depth is None or att is None or rate is None:
            return None
        c, dt, mdl, g = self.config, self.period, self.model, self.gains
        obs = self.observer
        ref = self.reference(t)
        p_ref, v_ref, a_ref = ref[0].tolist(), ref[1].tolist(), ref[2].tolist()
        # 1. estimation
        first = self._t is None
        cf = self.current_filter
        if first:                         # start on the first readings, at rest
            obs.reset((pos_xy[0], pos_xy[1], depth[0]), t=t)
            self._fresh("position", stamps, t)
            self._fresh("depth", stamps, t)
            if cf is not None:
                cf.reset((float(pos_xy[0]), float(pos_xy[1])))
        else:
            obs.predict(self.a_applied, t - self._t)
            if cf is not None:
                cf.predict(*self._cf_input, t - self._t)
            if self._fresh("position", stamps, t):
                obs.correct(0, float(pos_xy[0]), t)
                obs.correct(1, float(pos_xy[1]), t)
                if cf is not None and self._dvl is None:
                    cf.correct((float(pos_xy[0]), float(pos_xy[1])))
            if self._fresh("depth", stamps, t):
                obs.correct(2, float(depth[0]), t)
        self._t = t
        p_hat = obs.p if nav is None or nav[0] is None else nav[0]
        measured_v = nav is not None and nav[1] is not None    # (a navigation filter's)
        v_hat = nav[1] if measured_v else obs.v
        phi, theta, psi = float(att[0]), float(att[1]), float(att[2])
        q_m, r_m = float(rate[1]), float(rate[2])
        R = body_to_ned(phi, theta, psi)
        mb = self._m
        if self._dvl is not None and not first:
            vb = readings.get("velocity")
            if vb is not None and self._fresh("velocity", stamps, t):
                vn = rot(R, [float(vb[0]), float(vb[1]), float(vb[2])])
                sd = self._dvl[0] + self._dvl[1] * math.sqrt(vn[0] ** 2 + vn[1] ** 2 + vn[2] ** 2)
                cf.correct_velocity(vn, sd * sd)
                self._cf_seen = t if stamps is None else stamps["velocity"]
        # the current and the flow along the hull, from d^ through the nominal model
        # (in transit, across the hull only: estimation.FlowEstimate); the side force the
        # observer was told over the last period is put back first
        moving = self.guidance.moving(v_ref)
        c_hat, u_r = self.flow_estimate.update(phi, theta, psi, R, v_hat, obs.d, dt, moving,
                                               q_m, r_m, obs.scale, self._fins,
                                               (self._side_told, self._told_lift))
        # holding station on those fixes, the current and the flow along the hull are the
        # filter's: nearer the plant's than the force inversion's on every row (along the hull
        # 0.026-0.035 m/s against 0.036-0.151; history 26), whose along-hull part is not
        # observable at rest and read a phantom current of 0.2-0.3 m/s in still water
        # ... and the observer is told the hull's nominal side force at that current as if it
        # were thrust (its d^ then holds only what the model leaves out), faded out across the
        # flight band: in flight, told, the loop departed (history 25)
        cf_live = cf is not None and (self._dvl is None or t - self._cf_seen <= self._cf_stale)
        held = self.guidance.filtered          # (the last period's: whose flow speed u_w is)
        self.guidance.filtered = filtered = cf_live and not moving
        self._side_told = 0.0
        if filtered:
            cn, ce = cf.current
            c_hat = (cn, ce, c_hat[2])
            ub, vb, wb = rot_t(R, [v_hat[0] - cn, v_hat[1] - ce, v_hat[2] - c_hat[2]])
            u_r = abs(ub)
            self._side_told = (1.0 - self.guidance.w) * mdl.side_force(ub, vb, wb, q_m, r_m,
                                                                       self._fins[0])
        self.u_r = u_r
        # every bandwidth follows the authority the flow gives (design.py, bandwidth_scale), at
        # the reference's speed (in transit the flow speed to within the current; the estimate
        # u_r is too noisy to schedule on; holding station lambda = 1)
        self.scale = lam = bandwidth_scale(math.hypot(*v_ref), mdl.crossover_speed)
        obs.scale = self.guidance.scale = self.attitude.scale = self.alloc.scale = lam
        # ... but holding station on the filter, in flight the yaw loop carries the law's
        # lateral force through the crab, which shrinks as 1/u^2: its factor u_w / u_c above
        # the flight's onset (design.py; u_w the guidance's of the last period, so only if
        # that one was on the filter too: else u_w is the force inversion's, which reads high)
        self.attitude.yaw_scale = (bandwidth_scale(self.guidance.u_w, g.branch_speed)
                                   if filtered and held else lam)
        # 2. position law
        # (plain-float lists written out: per control period, comprehensions cost microseconds)
        l1 = [p_hat[0] - p_ref[0], p_hat[1] - p_ref[1], p_hat[2] - p_ref[2]]
        l2 = [v_hat[0] - v_ref[0], v_hat[1] - v_ref[1], v_hat[2] - v_ref[2]]
        xi, P = 1.0, 1.0
        if c.kind == "pid":
            ig = self.pid_integral
            kp, kd, ki = lam * lam * g.pid_kp, lam * g.pid_kd, lam ** 3 * g.pid_ki
            u_law = [-(kp * l1[i] + kd * l2[i] + ki * ig[i]) for i in range(3)]
        else:
            k1, k2 = lam * lam * g.k1, lam * g.k2
            u_law = [-(k1 * l1[0] + k2 * l2[0]), -(k1 * l1[1] + k2 * l2[1]), -(k1 * l1[2] + k2 * l2[2])]
        u_free = u_law
        if self.gate is not None:
            gain = float(self.gate.step(t, 1.0))     # K0 + xi Ku
            xi, P = float(self.gate.xi), float(self.gate.P)
            u_free = [gain * u_law[0], gain * u_law[1], gain * u_law[2]]
        amax = g.accel_max
        u = [min(amax, max(-amax, u_free[0])), min(amax, max(-amax, u_free[1])),
             min(amax, max(-amax, u_free[2]))]
        clipped = u != u_free
        if c.kind == "pid":               # integrate unless the output is clipped (anti-windup)
            for i in range(3):
                if u[i] == u_free[i]:
                    self.pid_integral[i] += l1[i] * dt
        thruster_on = not (self.gate is not None and xi == 0.0 and c.K0 == 0.0)
        od = obs.d
        a_cmd = [u[0] + a_ref[0] - od[0], u[1] + a_ref[1] - od[1], u[2] + a_ref[2] - od[2]]
        b = rot_t(R, a_cmd)
        F_ned = rot(R, [mb[0] * b[0], mb[1] * b[1], mb[2] * b[2]])
        F_ned[2] += mdl.net_buoyancy
        b = rot_t(R, od)
        F_ff = rot(R, [-mb[0] * b[0], -mb[1] * b[1], -mb[2] * b[2]])
        F_ff[2] += mdl.net_buoyancy
        # the velocity the law wants: its virtual control on the reference's velocity (the
        # rounded path turns no faster than the hull can: nothing to lead)
        kv = lam * (g.pid_kp / g.pid_kd if c.kind == "pid" else g.k1 / g.k2)
        v_want = [v_ref[0] - kv * l1[0], v_ref[1] - kv * l1[1], v_ref[2] - kv * l1[2]]
        # 3.-5. guidance, attitude, allocation
        # the path's turn rate, averaged over the attitude loop's time constant either side (a
        # step of rate at an arc's end, which the hull cannot follow, becomes a ramp)
        track_rate = self._track_rate
        r_path = 0.0 if track_rate is None else track_rate(t, 1.0 / (lam * g.attitude_omega))
        # (the observer told the hull's force has a velocity as sharp as a measured one)
        X, Z = self.guidance.step(F_ned, psi, theta, v_ref, c_hat, u_r, dt, v_want, F_ff, r_path,
                                  measured_velocity=measured_v or cf_live)
        # (the pitch integral holding station on the filter's flow speed only: attitude.py)
        N, M = self.attitude.step(self.guidance.psi_ref, self.guidance.theta_ref, psi, theta,
                                  q_m, r_m, u_r, self.guidance.alpha_ref,
                                  self.guidance.r_ref, self.guidance.beta_ref,
                                  self.guidance.w if filtered else None, dt)
        cmd = self.alloc.allocate(X, Z, N, M, u_r, self.guidance.w, dt)
        self._fins = (cmd.fins[0], cmd.fins[2])
        if not thruster_on:
            cmd.thrust = 0.0
        # what the thruster will apply over this period, as an NED acceleration (eq. 12's u)
        T_cmd = min(mdl.thrust_max, max(mdl.thrust_min, cmd.thrust))
        T_mean = T_cmd + (self.thrust_state - T_cmd) * self._thrust_mean
        self.thrust_state = T_cmd + (self.thrust_state - T_cmd) * self._thrust_decay
        # ... plus, in flight, the hull lift of the angle of attack the guidance holds (its
        # vertical actuator: the observer is told it as the thrust). Left to d^, the law's
        # -M d^ undoes the lift it asked for: in transit a loop that rang; holding station the
        # depth settles off by that lift over the law's stiffness whenever a steady vertical
        # force (a trim error) is held (docs/control.md history 32). Holding station on the
        # current filter's flow speed only: the force inversion's reads flight in still water
        fb = list(self.alloc.mean_force(T_mean))
        tail_y, tail_z = fb[1], fb[2]
        fb[1] += self._side_told
        w_f = self.guidance.w
        self._told_lift = 0.0             # (the flow estimate puts it back into d^)
        if w_f > 0.0 and (self.guidance.transit or filtered):
            sa = math.sin(theta - self.guidance.gamma)
            if self.guidance.full_map:    # (and the pitched hull's cross-flow drag, as it asked)
                self._told_lift = -w_f * u_r * u_r * (abs(mdl.Z_uw) * sa
                                                      + abs(mdl.Z_ww) * sa * abs(sa))
            else:
                self._told_lift = -w_f * abs(mdl.Z_uw) * u_r * u_r * sa
            fb[2] += self._told_lift
        # ... and holding station in flight, across the hull, the lateral force the law asked of
        # the crab (the wanted force as the guidance low-passes it for the attitude targets):
        # with a current to crab in, the crab's lift, ungated and as slow as the heading, is the
        # actuator there, and what it delivers otherwise goes to d^ (the extended-state
        # observer told the input commanded, as in active disturbance rejection). Told as
        # delivered, asked minus delivered held the hull 0.1-0.3 m off the point at 0.35 m/s
        # (history 35, 36)
        if w_f > 0.0 and self.guidance.flow and not self.guidance.transit:
            fw = rot_t(R, self.guidance.F_filt)
            fb[1] = w_f * fw[1] + (1.0 - w_f) * fb[1]
            self._side_told = fb[1] - tail_y    # (the flow estimate puts it back into d^)
            # ... and vertically where the held pitch makes the vertical force (its whole map),
            # within what a held pitch can make there (NominalModel.heave_capacity at the tail's
            # cross force): told beyond it, d^ winds (a 1 N trim error at 0.35 m/s, seeds 1-8:
            # 0.34 -> 1.1 m). Told as delivered, the pitch's shortfall held the depth up to
            # 0.2-0.3 m off the point (history 37)
            if self.guidance.full_map:
                cap = mdl.heave_capacity(self.guidance.u_w, self.config.design.pitch_max,
                                         self.alloc.cross_capacity(X))
                fb[2] = w_f * max(-cap, min(cap, fw[2])) + (1.0 - w_f) * fb[2]
                self._told_lift = fb[2] - tail_z
        F_thr = rot(R, fb)
        F_thr[2] -= mdl.net_buoyancy
        b = rot_t(R, F_thr)
        self.a_applied = a = rot(R, [b[0] / mb[0], b[1] / mb[1], b[2] / mb[2]])
        if cf is not None:                # the thrust's part, for the current filter's model
            cp, sp, ty = math.cos(psi), math.sin(psi), self._side_told / mb[1]
            self._cf_input = ([a[0] + sp * ty, a[1] - cp * ty], psi, r_m, self._fins[0])
        saturated = bool(clipped or (thruster_on and (
            T_cmd >= mdl.thrust_max - 1e-9 or (T_cmd <= mdl.thrust_min + 1e-9 and T_cmd < 0))))
        self.n_steps += 1
        self.n_saturated += saturated
        est = np.array([*p_hat, *v_hat])
        return ControlOutput(cmd, xi, P, est, np.array(a_cmd), saturated)
