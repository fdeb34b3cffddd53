"""Every gain of the vehicle loop, derived from the nominal model and a few named design choices.

The design choices (`DesignChoices`, scenario section [controller.design]) are the only numbers
set by hand; `derive` turns them and the controller's nominal model into the gains, which a run
writes to gains.json. docs/control.md gives the derivations and the history of the choices.

Position (the paper's law, per NED axis): backstepping u = -(k1 l1^ + k2 l2^) with
k2 = beta H b2, k1 = k2 H b1 (eqs. 26, 44-46) has the closed-loop poles
H * roots(s^2 + beta b2 s + beta b1 b2) on the double integrator: they scale with H, so H is
chosen to put the slower one at -omega_p. b1, b2 are the paper's synthesis from (Cf, Cg).
PID baseline: a triple pole at -omega_p (kp = 3 w^2, ki = w^3, kd = 3 w).
Observer: position and velocity poles at -observer_ratio * omega_p, disturbance pole at
-disturbance_ratio * omega_p, chosen at the shipped fixes (REFERENCE_FIXES). A fix of another
noise density r = sigma^2 / rate moves them by (r_ref / r)^(1/6): the steady-state Kalman filter
of the observer's triple integrator (p, v, d with d driven by white noise of density q) has its
poles at (q / r)^(1/6). Never faster than chosen: the loops it feeds were sized for that.
Attitude: natural frequency attitude_ratio * omega_p (inner loop faster than the position loop
it serves), damping ratio attitude_damping, on the nominal inertia including added inertia.
Holding station pitch has integral action besides, a real pole at the designed disturbance
pole w_i = disturbance_ratio * omega_p (the moment the actuators do not deliver, estimated at
the bandwidth the force's is; not moved by the fixes as the observer's is): closed loop
(s^2 + 2 zeta w_a s + w_a^2)(s + w_i), so kp = I w_a (w_a + 2 zeta w_i) - k(u) (not below
zero: below about 0.23 m/s the righting moment alone is stiffer), kd = I (2 zeta w_a + w_i),
ki = I w_a^2 w_i.
Bandwidth schedule: the bandwidths above hold up to the crossover flow speed u*
(NominalModel.crossover_speed), where the hull's lift takes over the lateral and vertical
forces; above it that authority grows as u^2 while a loop at bandwidth omega demands
accelerations ~ omega^2, so every bandwidth (the paper's high gain H with it) scales by
`bandwidth_scale(u) = max(1, u / u*)`: the demand stays the same fraction of the authority.
Holding station in flight the crab carries the law's lateral force (the hull's lift across
it, |Y_uv| u^2 per rad), so the yaw loop is inside the position loop there. For a given
lateral force the crab, and the yaw moment I w_a^2 beta the loop asks to move it, go as
w_a^2 / u^2: the yaw loop's bandwidth scales by `bandwidth_scale(u_w, u_c)` (u_w the
guidance's flow speed on the current filter, u_c = NominalModel.branch_speed(pitch_max) where
flight begins), which keeps that moment at its value at the flight's onset. The pitch loop
and the law stay at lambda (docs/control.md history 38-39: faster, the pitch loop measured
worse on the heavy trim, the law cost thrust energy).
Acceleration limit per axis: what the tail makes across the hull at full thrust,
T_max sin(tilt_max) / (m - Y_vdot).
Tilt-cone alternation (allocation.py): swing time 2 tilt_max / slew_rate, impulse per side
m_x dither_speed, axial allowance their ratio, both scaled with the bandwidths (the surge
jitter accepted is then the same fraction of the speed above u*). Crab limit: the yaw moment
the rudders and the tail (drag-balancing thrust plus that allowance, tilted to the rim) hold
against the Munk moment at the flow speed, at most crab_max (NominalModel.crab_limit).
Current filter (estimation.CurrentFilter): its current wander and unmodelled-force densities
from the observer's design density (derive, below).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .nominal import NominalModel
from .synthesis import synthesise


# the fixes (rate Hz, noise m) the observer ratios are chosen at: the shipped sensors
REFERENCE_FIXES = {"position": (5.0, 0.05), "depth": (10.0, 0.02)}


def fix_scale(kind: str, fix) -> float:
    """The observer's bandwidth factor for a `kind` fix (rate Hz, noise m): (r_ref / r)^(1/6),
    r = noise^2 / rate, at most 1; 1 for fix None (unknown)."""
    if fix is None:
        return 1.0
    rate, noise = fix
    ref_rate, ref_noise = REFERENCE_FIXES[kind]
    r, r_ref = noise * noise / rate, ref_noise * ref_noise / ref_rate
    return 1.0 if r <= r_ref else (r_ref / r) ** (1.0 / 6.0)


def _f(default, doc: str, unit: str, **schema):
    return field(default=default, metadata={"doc": doc, "unit": unit, **schema})


@dataclass
class DesignChoices:
    position_bandwidth: float = _f(0.1, "omega_p: slower closed-loop pole of the position law",
                                   "rad/s", min=1e-3, max=10.0)
    observer_ratio: float = _f(4.0, "observer position/velocity poles at this multiple of "
                               "omega_p", "1", min=1.0, max=100.0)
    disturbance_ratio: float = _f(2.0, "observer disturbance pole at this multiple of omega_p",
                                  "1", min=1e-3, max=100.0)
    attitude_ratio: float = _f(6.0, "attitude loops' natural frequency as a multiple of omega_p",
                               "1", min=1.0, max=100.0)
    attitude_damping: float = _f(0.8, "attitude loops' damping ratio", "1", min=0.05, max=5.0)
    crab_max: float = _f(0.15, "largest crab angle (heading offset from the flow) for lateral "
                         "force; the tilt cone holds less (gains.json crab_max)", "rad", min=0.0,
                         max=1.5)
    pitch_max: float = _f(0.4, "largest pitch target; hovering, the tail's vertical force is "
                          "capped at what pitches the hull this much", "rad", min=0.0, max=1.5)
    dither_speed: float = _f(0.1, "surge-speed jitter accepted while the tilt cone alternates "
                             "forward and reverse thrust (allocation.py); holding station, and "
                             "scaled with the bandwidths above the crossover speed (the same "
                             "fraction of the speed)", "m/s", min=1e-4, max=1.0)
    flight_band: float = _f(0.2, "the hover-to-flight blend spans u_c +- this fraction of it, "
                            "u_c the flow speed at which a pitch held at pitch_max makes as much "
                            "vertical force as hovering (NominalModel.branch_speed, 0.28 m/s)",
                            "1", min=0.01, max=0.99)
    speed_floor: float = _f(0.1, "flow speed assumed at least when sizing crab and fin angles; "
                            "below it the base heading is held", "m/s", min=1e-3)


@dataclass
class Gains:
    """Derived values (gains.json). Units: SI; accelerations m/s^2, moments N m."""
    H: float
    b1: float
    b2: float
    k1: float                 # 1/s^2
    k2: float                 # 1/s
    law_poles: list           # rad/s
    law_omega: float          # omega_p, rad/s
    pid_kp: float
    pid_ki: float
    pid_kd: float
    observer_poles: list      # rad/s, horizontal axes (x, y NED)
    depth_observer_poles: list  # rad/s, the depth axis
    observer_gains: list      # continuous H K1, H^2 K2, H^3 K3
    accel_max: float
    attitude_omega: float
    yaw_kp0: float            # N m/rad at rest (grows with the Munk stiffness |N_uv| u^2)
    yaw_kd: float             # N m s/rad
    pitch_kp0: float          # N m/rad at rest, the PD pair (in transit)
    pitch_kd: float           # N m s/rad, the PD pair
    pitch_ki: float           # N m/(rad s): holding station, with the integral's pole
    pitch_omega_i: float      # rad/s: the integral's pole (the disturbance pole)
    crossover_speed: float    # m/s
    branch_speed: float       # m/s: u_c, flight's onset holding station (the yaw schedule's)
    hover_heave_max: float    # N
    dither_speed: float       # m/s
    swing_time: float         # s: the tilt across the cone, 2 tilt_max / slew_rate
    dither_impulse: float     # N s: m_x dither_speed
    dither_force: float       # N: the axial excess allowance, dither_impulse / swing_time
    current_q_c: float = 0.0  # m^2/s^3: the current filter's current wander (estimation.py)
    current_q_v: float = 0.0  # m^2/s^3: the current filter's unmodelled-force density
    paper_synthesis: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return asdict(self)


def bandwidth_scale(u: float, u_star: float) -> float:
    """The factor lambda on every bandwidth at flow speed u along the hull (see above)."""
    return max(1.0, u / u_star)


def law_poles(H: float, b1: float, b2: float, beta: float = 1.0) -> np.ndarray:
    return np.sort(np.roots([1.0, beta * H * b2, beta * H * H * b1 * b2]).real)


def derive(model: NominalModel, choices: DesignChoices, Cf: float, Cg: float,
           beta: float = 1.0, fixes: dict | None = None) -> Gains:
    """`fixes`: {"position": (rate, noise), "depth": (rate, noise)} of the fixes the observer
    gets (None or a missing kind: the reference fixes)."""
    fixes = fixes or {}
    syn = synthesise(Cf, Cg, 1.0, 1.0, 1.0)
    b1, b2 = syn.b1, syn.b2
    slow = abs(law_poles(1.0, b1, b2, beta)).min()      # the slower pole at H = 1
    wp = choices.position_bandwidth
    H = wp / slow
    k2 = beta * H * b2
    k1 = k2 * H * b1
    wo, wd = choices.observer_ratio * wp, choices.disturbance_ratio * wp
    fh, fz = fix_scale("position", fixes.get("position")), fix_scale("depth", fixes.get("depth"))
    obs_poles = [-wo * fh, -wo * fh, -wd * fh]
    wa = choices.attitude_ratio * wp
    ia, ip = model.I_yaw, model.I_pitch
    ta = model.thrust_max * math.sin(model.tilt_max)
    swing = 2 * model.tilt_max / model.slew_rate
    # the current filter's noise, from the observer's design density q_d = r_ref omega_o^6 (its
    # poles at (q_d / r)^(1/6), REFERENCE_FIXES): the current wander that makes it through the
    # hull's lift at the crossover speed, q_c = q_d / a^2 with a = |Y_uv| u* / m_y, and as a
    # velocity noise at the observer's bandwidth, q_v = q_d / omega_o^2
    rate, noise = REFERENCE_FIXES["position"]
    q_d = noise * noise / rate * wo ** 6
    a_lift = abs(model.Y_uv) * model.crossover_speed / model.m_axis[1]
    return Gains(
        H=H, b1=b1, b2=b2, k1=k1, k2=k2,
        law_poles=[float(p) for p in law_poles(H, b1, b2, beta)], law_omega=wp,
        pid_kp=3 * wp * wp, pid_ki=wp ** 3, pid_kd=3 * wp,
        observer_poles=obs_poles, depth_observer_poles=[-wo * fz, -wo * fz, -wd * fz],
        observer_gains=[float(c) for c in np.poly(obs_poles)[1:]],
        accel_max=ta / model.m_axis[1],
        attitude_omega=wa,
        yaw_kp0=ia * wa * wa, yaw_kd=2 * choices.attitude_damping * ia * wa,
        pitch_kp0=max(0.0, ip * wa * wa - model.righting),
        pitch_kd=2 * choices.attitude_damping * ip * wa, pitch_ki=ip * wa * wa * wd,
        pitch_omega_i=wd,
        crossover_speed=model.crossover_speed,
        branch_speed=model.branch_speed(choices.pitch_max),
        hover_heave_max=model.righting * math.sin(choices.pitch_max) / model.lever,
        dither_speed=choices.dither_speed, swing_time=swing,
        dither_impulse=model.m_axis[0] * choices.dither_speed,
        dither_force=model.m_axis[0] * choices.dither_speed / swing,
        current_q_c=q_d / (a_lift * a_lift), current_q_v=q_d / (wo * wo),
        paper_synthesis={"Cf": Cf, "Cg": Cg, "b1": b1, "b2": b2, "d20": syn.d20,
                         "d21": syn.d21, "d22": syn.d22, "beta": beta},
    )
