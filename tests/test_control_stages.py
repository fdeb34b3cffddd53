"""The vehicle controller's stages, each on its own: nominal model, estimation, design, attitude,
guidance, allocation (auv_mj/control/). Expected values come from the equations written out here,
never from the code under test."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_mj.control.allocation import TailAllocation
from auv_mj.control.attitude import AttitudeControl
from auv_mj.control.design import DesignChoices, derive
from auv_mj.control.estimation import CurrentFilter, ExtendedObserver, _hull_accel, correction_gain
from auv_mj.control.guidance import Guidance
from auv_mj.control.nominal import NominalModel
from auv_mj.params import load_params
from auv_mj.thruster import cone
from auv_mj.frames import wrap_scalar

P = load_params()
MODEL = NominalModel.from_params(P)
CHOICES = DesignChoices()
GAINS = derive(MODEL, CHOICES, 0.1, 0.1)
DT = 0.05


# --- nominal model --------------------------------------------------------------------------
def test_nominal_model_is_the_table():
    assert MODEL.m_axis == (P["m"] - P["X_udot"], P["m"] - P["Y_vdot"], P["m"] - P["Z_wdot"])
    assert MODEL.lever == -P["x_prop"] and MODEL.tilt_max == P["tilt_max"]
    assert MODEL.reversible and not MODEL.azimuthing
    az = NominalModel.from_params(load_params(thruster="azimuthing"), "azimuthing")
    assert az.azimuthing and az.tilt_max == pytest.approx(math.pi / 2)


def test_at_the_crossover_speed_a_tail_force_makes_no_net_vertical_force():
    u = MODEL.crossover_speed
    Z = 1.0                                        # N down at the tail
    k_net = P["zg"] * P["m"] * P["g"] - abs(P["M_uw"]) * u * u   # N m/rad
    theta = -P["x_prop"] * Z / k_net               # the pitch it holds (nose up)
    lift = abs(P["Z_uw"]) * u * u * theta          # N up
    assert Z - lift == pytest.approx(0.0, abs=1e-9)
    assert 0.3 < u < 0.4                           # ~0.36 m/s for REMUS
    assert MODEL.hover_heave_gain(0.0) == 1.0 and MODEL.hover_heave_gain(u) == pytest.approx(0.0, abs=1e-9)


def test_branch_speed_is_where_the_flight_branch_at_pitch_max_matches_the_hover_branch():
    """The steady vertical force of a held pitch, F = (L - K) theta + D theta |theta| (lift,
    tail force holding the pitch, the pitched hull's cross-flow drag), maximised over a grid of
    pitches in each sense within pitch_max: equal at u_c, the hover sense stronger below it, the
    flight sense above; u_c below the linear crossover u*."""
    tm = CHOICES.pitch_max
    th = np.linspace(0.0, tm, 4001)

    def capacities(u):
        L, D = abs(P["Z_uw"]) * u * u, abs(P["Z_ww"]) * u * u
        K = (P["zg"] * P["m"] * P["g"] - abs(P["M_uw"]) * u * u) / -P["x_prop"]
        F = (L - K) * th + D * th * th
        return float(np.max(-F)), float(F[-1])        # hover sense, flight sense at pitch_max

    uc = MODEL.branch_speed(tm)
    hover, flight = capacities(uc)
    assert hover == pytest.approx(flight, rel=2e-3) and hover > 0.1
    assert 0.2 < uc < MODEL.crossover_speed - 0.05          # 0.28 m/s against u* = 0.36
    h, f = capacities(0.9 * uc)
    assert h > f
    h, f = capacities(1.1 * uc)
    assert f > h


def _held_pitch(theta, u):
    """(vertical force N up, tail force N) of a pitch theta held by the tail at rest in a flow u,
    from the force and moment balance written out: the tail force f (down, at lever l aft) holds
    the pitch against the righting moment less the Munk moment, l f = (z_g W - |M_uw| u^2)
    theta; the hull adds its lift |Z_uw| u^2 theta and its cross-flow drag, up for nose up."""
    l = -P["x_prop"]
    f = (P["zg"] * P["m"] * P["g"] - abs(P["M_uw"]) * u * u) * theta / l
    up = abs(P["Z_uw"]) * u * u * theta + abs(P["Z_ww"]) * u * u * theta * np.abs(theta)
    return up - f, f


@pytest.mark.parametrize("u", [0.0, 0.1, 0.2, 0.25, 0.28, 0.3, 0.35, 0.5])
def test_heave_capacity_is_the_largest_force_a_held_pitch_makes_within_its_limits(u):
    th = np.linspace(-CHOICES.pitch_max, CHOICES.pitch_max, 40001)
    F, f = _held_pitch(th, u)
    for cross in (1.0, 2.6, 100.0):
        ok = np.abs(f) <= cross
        assert MODEL.heave_capacity(u, CHOICES.pitch_max, cross) == pytest.approx(
            float(np.max(np.abs(F[ok]))), rel=1e-3, abs=1e-4)
    # (the flight branch's pitch makes the force asked: above u* at any force, below it beyond
    # the branch's start)
    for Fw in (-2.0, -0.5, 0.5, 2.0):
        t = MODEL.flight_pitch(Fw, u)
        if u > 0.0:
            assert _held_pitch(t, u)[0] == pytest.approx(Fw, rel=1e-9)
            assert MODEL.held_pitch_force(t, u) == pytest.approx(Fw, rel=1e-9)


def test_a_steady_vertical_load_has_a_gap_between_hover_and_flight():
    """The static bound on a trim error held at rest in a current (docs/control.md): at the
    tilt cone's cross force at rest (2.6 N) and pitch_max, about 1.4 N at 0.2 m/s, only
    0.3 N near u_c = 0.28 m/s, 2.3 N at 0.35 m/s."""
    cap = lambda u: MODEL.heave_capacity(u, CHOICES.pitch_max, 2.6)
    uc = MODEL.branch_speed(CHOICES.pitch_max)
    assert 1.3 < cap(0.2) < 1.5 and 2.2 < cap(0.35) < 2.5
    assert cap(uc) < 0.4 and all(cap(uc * f) > cap(uc) for f in (0.9, 1.1))


def test_a_turn_at_rest_moves_the_hull_away_from_the_side_turned_to():
    """A tail cross force pulse there and back at rest (the plant): the hull turns and its
    origin moves sideways the other way; to first order, rigid body and the tail force alone, by
    the percussion offset I_yaw / (m_y l) per rad, the same whatever the pulse's size (drag and
    inertia scale alike). The plant's drag and the added-mass coupling make it 1.13 times that."""
    from auv_mj import Vehicle
    l = -P["x_prop"]
    xc = (P["Izz"] - P["N_rdot"]) / ((P["m"] - P["Y_vdot"]) * l)
    assert MODEL.percussion_offset == pytest.approx(xc, rel=1e-12)
    ratios = []
    for Y, T in ((1.0, 2.0), (0.25, 4.0)):
        ph = Vehicle().physics(dt=0.002)
        ph.reset([0.0, 0.0, 10.0, 0.0, 0.0, 0.0], [0.0] * 6)
        for y in (Y, -Y):                 # starboard at the tail: the nose turns to port
            ph.body_wrench = [0.0, y, 0.0, 0.0, 0.0, -l * y]
            for _ in range(int(T / 0.002)):
                ph.step()
        eta, _ = ph.state()
        assert eta[5] < -0.2 and eta[1] > 0.0          # turned to port, moved to starboard
        ratios.append(eta[1] / (-xc * eta[5]))
    assert ratios[0] == pytest.approx(ratios[1], rel=1e-2)
    assert 1.0 < ratios[0] < 1.25


def test_in_still_water_the_hull_turns_only_for_a_lateral_force_worth_the_turn():
    """No current, on the current filter's estimate: the base stays while the lateral force
    wanted is below the law's force for twice the displacement the turn makes (2 m_y k1 x_c per
    rad off), and turns along the force above it; on the force inversion's, whenever more than
    2 crab_max off."""
    xc = (P["Izz"] - P["N_rdot"]) / ((P["m"] - P["Y_vdot"]) * -P["x_prop"])
    off = 1.0                                        # the force wanted 1 rad off a north base
    F_turn = 2.0 * (P["m"] - P["Y_vdot"]) * GAINS.k1 * xc * off
    for scale, turns, filtered in ((0.8, False, True), (1.25, True, True), (0.8, True, False)):
        g = Guidance(MODEL, CHOICES, GAINS)
        g.filtered = filtered                        # (on the force inversion's c^: as before)
        F = scale * F_turn / math.sin(off)           # its lateral part is scale * F_turn
        Fn, Fe = F * math.cos(off), F * math.sin(off)
        g.step((0.0, 0.0, 0.0), 0.0, 0.0, (0, 0, 0), (0.0, 0.0, 0.0), 0.0, DT)   # base north
        for _ in range(3):
            g.step((Fn, Fe, 0.0), 0.0, 0.0, (0, 0, 0), (0.0, 0.0, 0.0), 0.0, DT)
        g.F_filt = [Fn, Fe, 0.0]                     # (the force as wanted, past its low pass)
        g.step((Fn, Fe, 0.0), 0.0, 0.0, (0, 0, 0), (0.0, 0.0, 0.0), 0.0, DT)
        assert (abs(wrap_scalar(g.psi_base - off)) < 1e-9) is turns, (scale, filtered, g.psi_base)
        assert turns or g.psi_base == 0.0


@pytest.mark.parametrize("u, v, w", [(0.2, 0.03, -0.01), (1.0, -0.1, 0.05), (-0.3, 0.02, 0.0)])
def test_flow_from_force_inverts_the_nominal_drag_and_lift(u, v, w):
    X = P["X_uu"] * u * abs(u)
    Y = P["Y_uv"] * abs(u) * v + P["Y_vv"] * v * abs(v)
    Z = P["Z_uw"] * abs(u) * w + P["Z_ww"] * w * abs(w)
    np.testing.assert_allclose(MODEL.flow_from_force(X, Y, Z), (u, v, w), atol=1e-12)


def test_crab_limit_is_the_yaw_moment_the_actuators_hold_against_the_munk_moment():
    u, A = 0.5, 2.0
    beta = MODEL.crab_limit(u, A, cap=10.0)
    fins = abs(P["N_uudr"]) * P["fin_max"] * u * u
    tail = -P["x_prop"] * math.tan(P["tilt_max"]) * (abs(P["X_uu"]) * u * u + A)
    assert abs(P["N_uv"]) * u * u * beta == pytest.approx(fins + tail)
    assert MODEL.crab_limit(u, A, cap=0.1) == 0.1


# --- estimation -----------------------------------------------------------------------------
@pytest.mark.parametrize("T", [0.05, 0.2, 1.0])
def test_fix_to_fix_error_dynamics_have_the_sampled_continuous_poles(T):
    poles = (-0.4, -0.4, -0.2)
    L = np.array(correction_gain(T, poles))
    Phi = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]])
    E = Phi @ (np.eye(3) - np.outer(L, [1.0, 0.0, 0.0]))
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(E).real), np.sort(np.exp(np.array(poles) * T)),
                               atol=1e-6)


def test_extended_observer_finds_velocity_and_a_constant_disturbance_from_1_hz_fixes():
    obs = ExtendedObserver(0.4, 0.2)
    obs.reset((0.0, 0.0, 0.0))
    p, v, d = np.zeros(3), np.array([0.05, -0.02, 0.0]), np.array([0.002, -0.001, 0.0005])
    a = np.array([0.001, 0.0, -0.0005])            # the known applied acceleration
    for k in range(1, 3001):                        # 150 s at 20 Hz, a fix every second
        t = k * DT
        v_old = v.copy()
        v = v + (a + d) * DT
        p = p + 0.5 * (v_old + v) * DT
        obs.predict(a, DT)
        if k % 20 == 0:
            for i in range(3):
                obs.correct(i, p[i], t)
    # exact fixes, exact prediction: the error decays at the designed poles (0.2 rad/s slowest:
    # exp(-0.2 * 150) ~ 1e-13 of the initial error)
    np.testing.assert_allclose(obs.d, d, atol=1e-9)
    np.testing.assert_allclose(obs.v, v, atol=1e-8)
    np.testing.assert_allclose(obs.p, p, atol=1e-8)


def test_a_fix_is_not_used_twice():
    obs = ExtendedObserver(0.4, 0.2)
    obs.reset((0.0, 0.0, 0.0), t=0.0)
    obs.correct(0, 1.0, 1.0)
    p = list(obs.p)
    obs.correct(0, 1.0, 1.0)                        # the same time: no second correction
    assert obs.p == p


# --- design ---------------------------------------------------------------------------------
def test_law_gains_put_the_slow_pole_at_the_position_bandwidth():
    roots = np.roots([1.0, GAINS.k2, GAINS.k1])
    assert np.all(roots.real < 0)
    assert abs(roots).min() == pytest.approx(CHOICES.position_bandwidth, rel=1e-9)
    # the paper's law: k2 = H b2, k1 = H^2 b1 b2 with eq. (45)-(46)'s b1 = 2.75, b2 = 19.032
    assert GAINS.b1 == pytest.approx(2.75) and GAINS.b2 == pytest.approx(19.03, abs=0.01)
    assert GAINS.k2 == pytest.approx(GAINS.H * GAINS.b2)
    assert GAINS.k1 == pytest.approx(GAINS.H ** 2 * GAINS.b1 * GAINS.b2)


def test_pid_has_a_triple_pole_at_the_position_bandwidth():
    roots = np.roots([1.0, GAINS.pid_kd, GAINS.pid_kp, GAINS.pid_ki])
    np.testing.assert_allclose(roots.real, -CHOICES.position_bandwidth, atol=1e-4)


def test_gains_follow_the_nominal_model_not_a_fixed_table():
    heavy = NominalModel.from_params(load_params({"Y_vdot": -35.5 * 1.2, "N_vdot": 1.93,
                                                  "Y_rdot": 1.93}))
    g = derive(heavy, CHOICES, 0.1, 0.1)
    assert g.accel_max == pytest.approx(P["thrust_max"] * math.sin(P["tilt_max"])
                                        / (P["m"] + 35.5 * 1.2))
    assert g.accel_max < GAINS.accel_max


# --- attitude -------------------------------------------------------------------------------
def _pitch_poly(att, u, w):
    """The pitch loop's closed-loop polynomial on the nominal axis I theta'' = -k(u) theta + M,
    from its probed coefficients: I s^3 + kd s^2 + (kp + k) s + ki (the PD pair: ki = 0)."""
    I = MODEL.I_pitch
    k = MODEL.righting - abs(MODEL.M_uw) * u * u
    M0 = att.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, u, w=w)[1]
    kp = -(att.step(0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, u, w=w)[1] - M0) / 1e-4
    kd = -(att.step(0.0, 0.0, 0.0, 0.0, 1e-4, 0.0, u, w=w)[1] - M0) / 1e-4
    ki = 0.0
    if w is not None:
        att.step(0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, u, w=w, dt=1.0)    # -1e-4 rad over 1 s
        ki = -(att.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, u, w=w)[1] - M0) / 1e-4
    return [I, kd, kp + k, ki], k


@pytest.mark.parametrize("u", [0.0, 0.3, 0.8])
def test_pitch_pd_pair_has_the_designed_frequency_and_damping(u):
    """The PD pair (in transit, and without the current filter): its poles are omega_a, zeta."""
    att = AttitudeControl(MODEL, CHOICES, GAINS)
    (I, kd, kk, _), k = _pitch_poly(att, u, None)
    wa, zeta = GAINS.attitude_omega, CHOICES.attitude_damping
    if wa * wa * I > k:                            # the hydrostatic stiffness is not wasted
        assert math.sqrt(kk / I) == pytest.approx(wa, rel=1e-3)
        assert kd / (2 * I * wa) == pytest.approx(zeta, rel=1e-3)


@pytest.mark.parametrize("u, scale", [(0.3, 1.0), (0.5, 1.0), (0.8, 1.0), (1.0, 2.0)])
def test_pitch_loop_with_the_integral_has_the_designed_poles(u, scale):
    """With the integral, the roots are the pair at omega_a, zeta and a real pole at the
    designed disturbance pole, all times the bandwidth schedule's factor."""
    att = AttitudeControl(MODEL, CHOICES, GAINS)
    att.scale = scale
    coeffs, _ = _pitch_poly(att, u, 1.0)
    wa, zeta = scale * GAINS.attitude_omega, CHOICES.attitude_damping
    wi = scale * CHOICES.disturbance_ratio * CHOICES.position_bandwidth
    got = np.sort_complex(np.roots(coeffs))
    want = np.sort_complex(np.roots(np.polymul([1.0, 2 * zeta * wa, wa * wa], [1.0, wi])))
    assert got == pytest.approx(want, rel=1e-6)


def test_pitch_integral_removes_the_offset_of_a_moment_delivered_in_part():
    """The nominal pitch axis at 0.35 m/s whose tail delivers only 70 % of the moment asked
    (the probability gain's off periods and the alternation's swings): on the PD pair it settles
    short of the target (-0.23 of -0.33 rad), with the integral at it. In the blend (w = 0.5)
    the integral leaks at (1 - w) omega_i and removes part of the offset; hovering (w = 0) it
    relaxes at its pole, omega_i."""
    u, dt, target = 0.35, 0.01, -0.33
    I = MODEL.I_pitch
    k = MODEL.righting - abs(MODEL.M_uw) * u * u

    def settle(w):
        att = AttitudeControl(MODEL, CHOICES, GAINS)
        theta = q = 0.0
        for _ in range(int(120.0 / dt)):
            M = att.step(0.0, target, 0.0, theta, q, 0.0, u, w=w, dt=dt)[1]
            q += dt * (0.7 * M - k * math.sin(theta)) / I
            theta += dt * q
        return theta, att
    theta_pd, _ = settle(None)
    assert abs(theta_pd - target) > 0.05
    theta_half, _ = settle(0.5)
    assert 0.1 * abs(theta_pd - target) < abs(theta_half - target) < 0.7 * abs(theta_pd - target)
    theta_i, att = settle(1.0)
    assert theta_i == pytest.approx(target, abs=1e-3)
    held = att.pitch_integral
    wi = CHOICES.disturbance_ratio * CHOICES.position_bandwidth
    n = int(5.0 / dt)
    for _ in range(n):                                   # hovering, at the target: no error
        att.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, w=0.0, dt=dt)
    # i' = -omega_i i, in the loop's forward-Euler steps
    assert att.pitch_integral == pytest.approx(held * (1.0 - wi * dt) ** n, rel=1e-9)


@pytest.mark.parametrize("u, yaw_scale", [(0.0, 1.0), (0.35, 1.25), (0.5, 1.79)])
def test_yaw_loop_on_its_own_factor_has_the_designed_poles_and_leaves_the_pitch(u, yaw_scale):
    """The nominal yaw axis I psi'' = |N_uv| u^2 psi + N on the probed PD: its poles at
    yaw_scale omega_a with damping zeta, the Munk stiffness compensated; the pitch moment is
    the schedule's alone (yaw_scale does not reach it)."""
    att = AttitudeControl(MODEL, CHOICES, GAINS)
    M_before = att.step(0.0, -0.1, 0.0, 0.05, 0.02, 0.0, u)[1]
    att.yaw_scale = yaw_scale
    I, k = MODEL.I_yaw, -abs(MODEL.N_uv) * u * u
    N0 = att.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, u)[0]
    kp = (att.step(1e-4, 0.0, 0.0, 0.0, 0.0, 0.0, u)[0] - N0) / 1e-4
    kd = -(att.step(0.0, 0.0, 0.0, 0.0, 0.0, 1e-4, u)[0] - N0) / 1e-4
    wa, zeta = yaw_scale * CHOICES.attitude_ratio * CHOICES.position_bandwidth, \
        CHOICES.attitude_damping
    assert math.sqrt((kp + k) / I) == pytest.approx(wa, rel=1e-6)
    assert kd / (2 * I * wa) == pytest.approx(zeta, rel=1e-6)
    assert att.step(0.0, -0.1, 0.0, 0.05, 0.02, 0.0, u)[1] == M_before


def test_yaw_loop_turns_toward_the_target_and_damps_the_rate():
    att = AttitudeControl(MODEL, CHOICES, GAINS)
    assert att.step(0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2)[0] > 0       # target to starboard
    assert att.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.2)[0] < 0       # turning to starboard
    # the Munk stiffness is compensated: more moment per rad at speed
    assert att.step(0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)[0] > att.step(0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[0]


@pytest.mark.parametrize("u", [0.5, 1.0])
def test_yaw_loop_follows_a_turning_target_without_lag(u):
    """The nominal yaw axis with its rate damping, I r' = N + N_ur u r, following a target that
    turns at r0 with r_ref = r0: no steady lag (on -kd r alone it would lag by
    (kd + |N_ur| u) r0 / kp, 0.1-0.2 rad here)."""
    att = AttitudeControl(MODEL, CHOICES, GAINS)
    att.scale = 2.0
    I, r0, dt = MODEL.I_yaw, 0.25, 0.001
    psi, r = 0.0, r0
    for k in range(int(20.0 / dt)):
        N = att.step(r0 * k * dt, 0.0, psi, 0.0, 0.0, r, u, r_ref=r0)[0]
        r += dt * (N + P["N_ur"] * u * r) / I
        psi += dt * r
    assert abs(wrap_scalar(r0 * 20.0 - psi)) < 1e-3
    assert r == pytest.approx(r0, rel=1e-3)


def test_yaw_loop_feeds_the_steady_turns_moments_forward():
    """On a steady turn's target (heading, rate and sideslip as wanted), the yaw moment is the
    one the turn needs of the actuators: the plant's yaw damping N_ur u r and the Munk moment
    N_uv u^2 beta of its sideslip, cancelled."""
    att = AttitudeControl(MODEL, CHOICES, GAINS)
    att.scale = 2.76
    u, r, beta = 1.0, 0.25, -0.108
    N = att.step(0.3, 0.0, 0.3, 0.0, 0.0, r, u, r_ref=r, beta_ref=beta)[0]
    assert N == pytest.approx(-(P["N_ur"] * u * r + P["N_uv"] * u * u * beta), rel=1e-12)
    # and the moment to the other side in a turn to port
    assert att.step(0.3, 0.0, 0.3, 0.0, 0.0, -r, u, r_ref=-r, beta_ref=-beta)[0] == pytest.approx(-N)


def steady_turn(kappa):
    """(beta, delta) of the steady turn of curvature kappa the rudders hold: the sway-yaw
    equilibrium written out from the table,
    [[Y_uv, Y_uudr], [N_uv, N_uudr]] [beta, delta] = -[Y_ur - m, N_ur] kappa."""
    A = np.array([[P["Y_uv"], P["Y_uudr"]], [P["N_uv"], P["N_uudr"]]])
    return np.linalg.solve(A, -np.array([P["Y_ur"] - P["m"], P["N_ur"]]) * kappa)


def test_turn_sideslip_is_the_steady_turn_the_rudders_hold():
    for kappa in (0.05, 0.25):
        beta, delta = steady_turn(kappa)
        assert MODEL.turn_sideslip(kappa) == pytest.approx(beta, rel=1e-12)
        # a turn to starboard: the nose inside the velocity (v < 0), the lift toward the centre
        assert beta < 0 and P["Y_uv"] * beta > 0
    assert MODEL.turn_sideslip(-0.1) == pytest.approx(-MODEL.turn_sideslip(0.1), rel=1e-12)


# --- guidance -------------------------------------------------------------------------------
def test_in_transit_the_hull_is_led_into_the_path_turn_and_told_its_rate():
    g = Guidance(MODEL, CHOICES, GAINS)
    v_ref, c_hat = [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    F = [2.0, 0.0, 0.0]
    g.step(F, 0.0, 0.0, v_ref, c_hat, 1.0, DT, v_want=v_ref, F_ff=F)
    assert g.transit and g.psi_ref == 0.0 and g.r_ref == 0.0            # a straight leg
    r_path = 0.2                                                        # 5 m radius to starboard
    g.step(F, 0.0, 0.0, v_ref, c_hat, 1.0, DT, v_want=v_ref, F_ff=F, r_path=r_path)
    beta = steady_turn(r_path / 1.0)[0]                                 # through the water at 1 m/s
    assert g.psi_ref - g.psi_base == pytest.approx(-beta, rel=1e-9) and g.psi_ref > 0
    assert g.r_ref == r_path
    assert g.beta_ref == pytest.approx(beta, rel=1e-9)
    # a shrunk arc turning faster than the hull can: the rate target and the lead held to the
    # tightest turn the planner allows
    g.step(F, 0.0, 0.0, v_ref, c_hat, 1.0, DT, v_want=v_ref, F_ff=F, r_path=5.0)
    assert g.r_ref == pytest.approx(g.turn_rate(1.0)) and g.turn_rate(1.0) < 5.0
    assert g.beta_ref == pytest.approx(MODEL.turn_sideslip(MODEL.turn_curvature()), rel=1e-9)
    # the curvature is the one through the water: a current from astern (0.2 m/s) makes the
    # same ground turn tighter through the water
    g.step(F, 0.0, 0.0, v_ref, [0.2, 0.0, 0.0], 0.8, DT, v_want=v_ref, F_ff=F, r_path=0.1)
    assert g.beta_ref == pytest.approx(MODEL.turn_sideslip(0.1 / 0.8), rel=1e-9)
    # holding station: no rate target
    g.step(F, 0.0, 0.0, [0.0, 0.0, 0.0], c_hat, 0.0, DT, v_want=[0.0, 0.0, 0.0], F_ff=F, r_path=r_path)
    assert not g.transit and g.r_ref == 0.0 and g.beta_ref == 0.0


def test_moving_off_from_station_keeping_keeps_the_heading_target():
    """Holding station the target is the base plus the crab; when the reference starts to
    move the transit aim starts from that target, not from the base (no jump of a crab)."""
    g = Guidance(MODEL, CHOICES, GAINS)
    c_hat = [-0.2, 0.0, 0.0]                       # a current from ahead (the hull faces north)
    F = [1.0, 3.0, 0.0]                            # a lateral force wanted: a crab
    for _ in range(5):
        g.step(F, 0.0, 0.0, [0.0, 0.0, 0.0], c_hat, 0.2, DT, v_want=[0.0, 0.0, 0.0], F_ff=F)
    held = g.psi_ref
    assert abs(wrap(held - g.psi_base)) > 1e-3      # crabbing
    v = [0.5, 0.0, 0.0]
    g.step(F, held, 0.0, v, c_hat, 0.7, 1e-9, v_want=[0.5, 0.0, 0.0], F_ff=F)
    assert g.transit and g.psi_ref == pytest.approx(held, abs=1e-6)


def test_holding_station_the_hull_faces_into_the_current_and_crabs_toward_the_force():
    g = Guidance(MODEL, CHOICES, GAINS)
    current = (0.3, 0.0, 0.0)                       # water flowing north
    for _ in range(20):                             # a force wanted to the east (starboard
        g.step((0.0, 0.5, 0.0), 0.5, 0.0, (0, 0, 0), current, 0.3, DT)  # of a hull facing south)
    # re-aimed into the current (south), then absorbing a little of the crab
    assert abs(wrap(g.psi_base - math.pi)) < CHOICES.crab_max
    # crabbed toward the force: a heading a little east of south (psi below pi), whose lift
    # pushes east
    assert wrap(g.psi_ref - g.psi_base) < 0 and math.sin(g.psi_ref) > 0


def test_the_whole_map_holds_through_the_upper_blend_once_in_full_flight():
    """On the current filter the pitch target is on the held pitch's whole map from full flight
    (w = 1) down through the blend to its centre u_c (w = 1/2, below which the hover branch is
    the stronger), weighted by w: before, a dip of the flow below the band's top dropped it to
    none (the linear flight gain is negative below u*), on 13-36 % of the control periods at
    0.35 m/s (docs/control.md history 37, 38). Released below u_c, and entered from below, the
    blend keeps the linear branch (no pitch below u*)."""
    load = 1.0                                       # N up: a heavy hull
    g = Guidance(MODEL, CHOICES, GAINS)
    g.filtered = True
    uc, fb = MODEL.branch_speed(CHOICES.pitch_max), CHOICES.flight_band
    lo, hi = (1.0 - fb) * uc, (1.0 + fb) * uc        # the filter's band, as documented

    def hold(U):
        for _ in range(400):
            g.step((0.0, 0.0, -load), 0.0, 0.0, (0, 0, 0), (-U, 0.0, 0.0), U, DT)

    def at(w):                                       # the flow speed of weight w
        return lo + w * (hi - lo)

    hold(0.35)
    assert g.w == 1.0 and g.full_map
    hold(at(0.75))
    assert 0.7 < g.w < 0.8 and g.full_map
    full = min(CHOICES.pitch_max, MODEL.flight_pitch(load, g.u_w))
    assert full > 0.0 and g.theta_ref == pytest.approx(g.w * full, rel=1e-9)
    hold(at(0.3))
    assert 0.25 < g.w < 0.35 and not g.full_map and g.theta_ref == 0.0
    hold(at(0.75))
    assert 0.7 < g.w < 0.8 and not g.full_map and g.theta_ref == 0.0


def test_in_flight_a_downward_force_pitches_the_nose_down():
    g = Guidance(MODEL, CHOICES, GAINS)
    for _ in range(100):
        X, Z = g.step((0.0, 0.0, 3.0), 0.0, 0.0, (0, 0, 0), (-0.8, 0.0, 0.0), 0.8, DT)
    assert g.w == 1.0 and g.theta_ref < 0.0 and Z == 0.0
    g = Guidance(MODEL, CHOICES, GAINS)
    X, Z = g.step((0.0, 0.0, 1.0), 0.0, 0.0, (0, 0, 0), (0.0, 0.0, 0.0), 0.0, DT)
    assert g.w == 0.0 and g.theta_ref == 0.0 and Z == pytest.approx(1.0)   # hovering: the tail


def test_holding_station_on_the_filter_a_steady_load_below_u_star_is_carried_by_the_pitch():
    """At 0.35 m/s (above the blend, below u*) the linear flight gain is negative: the old
    guidance asked for no pitch and a steady load went unanswered. On the current filter the
    pitch target is the held pitch whose whole map makes the load (here 1 N up: a heavy hull),
    nose up, on the larger of the flow speed low-passed and |c^|: at rest |c^| is the flow, in
    flight from the first step, unmoved by the alternation's surge jitter (+-0.05 m/s here, a
    1 s period)."""
    U, load = 0.35, 1.0
    g = Guidance(MODEL, CHOICES, GAINS)
    g.filtered = True
    for k in range(400):
        u_r = U + (0.05 if (k // 10) % 2 else -0.05)
        g.step((0.0, 0.0, -load), 0.0, 0.0, (0, 0, 0), (-U, 0.0, 0.0), u_r, DT)
        assert g.w == 1.0 and g.full_map
    u_w = max(g.u_filt, U)
    assert g.theta_ref > 0.0 and _held_pitch(g.theta_ref, u_w)[0] == pytest.approx(load, rel=1e-6)
    # moving through a weak current (driving back to the point: the flow the hull meets is its
    # own speed, not |c^|) the low-passed flow speed schedules it
    g = Guidance(MODEL, CHOICES, GAINS)
    g.filtered = True
    for k in range(400):
        g.step((0.0, 0.0, -load), 0.0, 0.0, (0, 0, 0), (-0.1, 0.0, 0.0), 0.45, DT)
    assert g.w == 1.0 and abs(g.u_filt - 0.45) < 1e-3
    assert _held_pitch(g.theta_ref, g.u_filt)[0] == pytest.approx(load, rel=1e-6)
    # on the force inversion's flow speed (no filter) the branch is read from u_r, about u*:
    # in the blend, and no pitch asked (the linear gain below u*)
    g = Guidance(MODEL, CHOICES, GAINS)
    g.step((0.0, 0.0, -load), 0.0, 0.0, (0, 0, 0), (-U, 0.0, 0.0), U, DT)
    assert 0.0 < g.w < 1.0 and g.theta_ref == 0.0


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


# --- allocation -----------------------------------------------------------------------------
def tail_force(cmd):
    a, b, T = cmd.gimbal_yaw, cmd.gimbal_pitch, cmd.thrust
    return np.array([T * math.cos(a) * math.cos(b), T * math.sin(a) * math.cos(b), -T * math.sin(b)])


def test_the_thrust_never_leaves_the_tilt_cone():
    rng = np.random.default_rng(7)
    al = TailAllocation(MODEL, GAINS, CHOICES.speed_floor)
    for _ in range(2000):
        X, Z, N, M = rng.normal(0, [2.0, 1.0, 1.0, 1.0])
        cmd = al.allocate(X, Z, N, M, abs(rng.normal(0, 0.5)), rng.random(), DT)
        tilt = math.acos(math.cos(cmd.gimbal_yaw) * math.cos(cmd.gimbal_pitch))
        assert tilt <= MODEL.tilt_max + 1e-9
        sp = al.gimbal_sp                           # where it is (slewing): inside too
        assert math.acos(math.cos(sp[0]) * math.cos(sp[1])) <= MODEL.tilt_max * math.sqrt(2) + 1e-9
        assert MODEL.thrust_min <= cmd.thrust <= MODEL.thrust_max


def test_a_yaw_moment_without_axial_demand_is_made_by_alternating_thrust():
    """The paper's three-rod tail at rest: a yaw moment wanted with no axial force. Forward and
    reverse thrust with opposite tilt both make it; alternated, the mean axial force is ~0."""
    al = TailAllocation(MODEL, GAINS, CHOICES.speed_floor)
    forces, signs = [], set()
    for _ in range(2000):                           # 100 s
        cmd = al.allocate(0.0, 0.0, 0.5, 0.0, 0.0, 0.0, DT)
        forces.append(tail_force(cmd))
        signs.add(np.sign(cmd.thrust))
    f = np.array(forces)
    N_mean = -MODEL.lever * f[:, 1].mean()
    assert N_mean > 0.25                            # the moment is made (wanted 0.5 N m) ...
    assert {-1.0, 1.0} <= signs                     # ... by both thrust directions ...
    assert abs(f[:, 0].mean()) < 0.1 * np.abs(f[:, 0]).mean()   # ... with no net axial force


@pytest.mark.parametrize("scale", [1.0, 2.5])
def test_the_alternations_yaw_authority_scales_with_the_bandwidth_schedule(scale):
    """A yaw moment beyond anything the tail gives, no axial force, fins dead (at rest): the
    mean cross force the alternation makes is at most tan(tilt_max) times its allowance
    scale * m_x dither_speed / swing_time, and reaches most of it; the axial impulse per side,
    scale * m_x dither_speed, sets the swings."""
    al = TailAllocation(MODEL, GAINS, CHOICES.speed_floor)
    al.scale = scale
    A = scale * MODEL.m_axis[0] * CHOICES.dither_speed / (2 * MODEL.tilt_max / MODEL.slew_rate)
    fy = []
    for _ in range(4000):                           # 200 s
        fy.append(tail_force(al.allocate(0.0, 0.0, 100.0, 0.0, 0.0, 0.0, DT))[1])
    fy = np.array(fy[400:])
    assert np.abs(fy).max() <= math.tan(MODEL.tilt_max) * A * (1 + 1e-9)
    assert -fy.mean() > 0.6 * math.tan(MODEL.tilt_max) * A


def test_fins_take_the_moments_first_with_way_on():
    al = TailAllocation(MODEL, GAINS, CHOICES.speed_floor)
    cmd = al.allocate(1.0, 0.0, 0.2, 0.0, 1.5, 1.0, DT)   # small yaw moment at 1.5 m/s
    assert P["N_uudr"] * 1.5 ** 2 * cmd.fins[0] == pytest.approx(0.2)
    assert cmd.gimbal_yaw == pytest.approx(0.0, abs=1e-12)  # nothing left for the tail


def test_one_way_propeller_never_reverses():
    m = NominalModel.from_params(load_params({"thrust_min": 0.0}))
    al = TailAllocation(m, derive(m, CHOICES, 0.1, 0.1), CHOICES.speed_floor)
    for X in (-3.0, -0.1, 0.0, 2.0):
        for _ in range(30):
            assert al.allocate(X, 0.3, 0.2, 0.0, 0.1, 0.0, DT).thrust >= 0.0


def test_azimuthing_variant_pushes_sideways():
    m = NominalModel.from_params(load_params(thruster="azimuthing"), "azimuthing")
    al = TailAllocation(m, derive(m, CHOICES, 0.1, 0.1), CHOICES.speed_floor)
    for _ in range(100):
        cmd = al.allocate(0.0, 0.0, -2.0, 0.0, 0.0, 0.0, DT)   # yaw to port: force to starboard
    f = tail_force(cmd)
    assert f[1] == pytest.approx(2.0 / m.lever, rel=1e-6) and abs(f[0]) < 1e-9


# --- the plant's tilt limiter (thruster.py) -------------------------------------------------
@pytest.mark.parametrize("a, b", [(0.5, 0.5), (-0.52, 0.3), (0.1, -0.6), (0.2, 0.1)])
def test_cone_limiter_keeps_the_azimuth_and_stays_on_or_inside_the_rim(a, b):
    t = P["tilt_max"]
    a2, b2 = cone(a, b, t)
    d = np.array([math.cos(a) * math.cos(b), math.sin(a) * math.cos(b), -math.sin(b)])
    d2 = np.array([math.cos(a2) * math.cos(b2), math.sin(a2) * math.cos(b2), -math.sin(b2)])
    assert math.acos(d2[0]) <= t + 1e-12
    if math.acos(d[0]) > t:
        assert math.acos(d2[0]) == pytest.approx(t)
        # the same azimuth of the tilt: the cross components are parallel
        assert d[1] * d2[2] - d[2] * d2[1] == pytest.approx(0.0, abs=1e-12)
        assert d[1] * d2[1] + d[2] * d2[2] > 0
    else:
        assert (a2, b2) == (a, b)


# --- transit: the turn the hull holds, the rounded reference, the bandwidth schedule -------
def test_turn_curvature_is_the_linear_steady_turn_the_fins_and_the_tail_hold():
    # the sway-yaw equilibrium written out from the table: A [beta, kappa] = -(b delta + t F),
    # F the cross force of the drag-balancing thrust at the cone's rim, per U^2
    A = np.array([[P["Y_uv"], P["Y_ur"] - P["m"]], [P["N_uv"], P["N_ur"]]])
    fins = np.linalg.solve(A, -np.array([P["Y_uudr"], P["N_uudr"]]) * P["fin_max"])
    F = abs(P["X_uu"]) * math.tan(P["tilt_max"])
    tail = np.linalg.solve(A, -np.array([1.0, P["x_prop"]]) * F)
    kappa = abs(fins[1]) + abs(tail[1])
    assert MODEL.turn_curvature() == pytest.approx(kappa, rel=1e-12)
    # (the hull unstable in yaw: a tighter, locked turn exists; this one is a few hull lengths,
    # with small drift angles)
    assert 2.0 < 1.0 / MODEL.turn_curvature() < 20.0 and abs(fins[0]) + abs(tail[0]) < 0.2
    # the azimuthing variant plans its turns on the fins alone
    az = NominalModel.from_params(load_params(thruster="azimuthing"), "azimuthing")
    assert az.turn_curvature() == pytest.approx(abs(fins[1]), rel=1e-12)


def test_rounded_path_is_tangent_continuous_at_the_turn_radius_and_stops_at_the_end():
    from auv_mj.metrics import cross_track
    from auv_mj.reference import Path, RoundedPath
    pts = [[0.0, 0.0, 10.0], [60.0, 0.0, 10.0], [60.0, 40.0, 12.0], [0.0, 40.0, 12.0]]
    R, V, a = 5.0, 1.0, 0.25
    ref = RoundedPath(Path(pts, V), R, a)
    t = np.arange(0.0, ref.duration + 5.0, 0.01)
    pos, vel, acc = (np.array(x) for x in zip(*(ref(ti) for ti in t)))
    speed = np.linalg.norm(vel, axis=1)
    cruise = t < ref.duration - V / a - 0.01
    assert np.allclose(speed[cruise], V, atol=1e-12)                 # the set speed ...
    # ... the velocity is the derivative of the position (no jumps: tangent continuous)
    assert np.abs(np.diff(pos, axis=0) / 0.01 - 0.5 * (vel[1:] + vel[:-1])).max() < 1e-3
    # on the arcs the centripetal acceleration is V^2 / R, nowhere more
    a_n = np.linalg.norm(acc[cruise], axis=1)
    assert a_n.max() == pytest.approx(V * V / R, rel=1e-9)
    # braking at a to rest exactly on the last point, and resting there after
    assert np.allclose(pos[-1], pts[-1]) and speed[-1] == 0.0
    assert ref.duration == pytest.approx((120.0 + math.hypot(40, 2) - 2 * R * (2 - math.pi / 2)
                                          * 1.0) / V + V / (2 * a), rel=2e-3)
    # a 90 deg fillet lies at most R (1 - cos 45 deg) off the nearer leg
    assert cross_track(pos, pts).max() == pytest.approx(R * (1 - math.cos(math.pi / 4)), rel=2e-2)


def test_rounded_path_track_rate_is_v_over_r_on_the_arcs_and_a_ramp_at_their_ends():
    from auv_mj.reference import Path, RoundedPath
    R, V, h = 5.0, 1.0, 0.5
    ref = RoundedPath(Path([[0.0, 0.0, 0.0], [30.0, 0.0, 0.0], [30.0, -30.0, 0.0]], V), R)
    t0 = (30.0 - R) / V                                   # the arc starts (a 90 deg turn to port)
    t1 = t0 + R * math.pi / 2 / V                         # ... and ends
    # the direction of travel from the positions (a central difference)
    for t in (5.0, t0 + 1.0, t0 + 4.0, t1 + 3.0):
        d = ref(t + 1e-4)[0] - ref(t - 1e-4)[0]
        assert ref.track_angle(t) == pytest.approx(math.atan2(d[1], d[0]), abs=1e-6)
    assert ref.track_rate(10.0, h) == 0.0 and ref.track_rate(t1 + 5.0, h) == 0.0
    assert ref.track_rate(0.5 * (t0 + t1), h) == pytest.approx(-V / R, rel=1e-9)
    # half the window on the arc at either end: half the rate
    assert ref.track_rate(t0, h) == pytest.approx(-V / (2 * R), rel=1e-9)
    assert ref.track_rate(t1, h) == pytest.approx(-V / (2 * R), rel=1e-9)


def test_track_rate_keeps_the_sense_of_a_u_turn_and_ignores_a_vertical_leg():
    from auv_mj.reference import Path, RoundedPath
    # a U-turn to port on a shrunk arc (radius 0.1 m): the rate is to port all through it
    ref = RoundedPath(Path([[0.0, 0.0, 0.0], [20.0, 0.0, 0.0], [20.0, -0.2, 0.0],
                            [0.0, -0.2, 0.0]], 1.0), 3.97)
    rates = [ref.track_rate(t, 0.6) for t in np.arange(15.0, 25.0, 0.01)]
    assert max(rates) <= 0.0 and min(rates) < -2.0
    total = (ref.track_angle(30.0) - ref.track_angle(0.0))
    assert total == pytest.approx(-math.pi, abs=1e-9)              # half a turn to port
    # east, then straight down: the horizontal direction stays east, no turn
    ref = RoundedPath(Path([[0.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 10.0, 10.0]], 1.0), 3.97)
    assert all(ref.track_rate(t, 0.6) == 0.0 for t in np.arange(0.0, 25.0, 0.05))
    assert ref.track_angle(15.0) == pytest.approx(math.pi / 2)
    # straight down first, then south: no direction before the first horizontal one, no turn
    ref = RoundedPath(Path([[0.0, 0.0, 10.0], [0.0, 0.0, 16.0], [-40.0, 0.0, 16.0]], 1.0), 3.97)
    assert all(ref.track_rate(t, 0.6) == 0.0 for t in np.arange(0.0, 50.0, 0.05))


def test_bandwidths_scale_with_speed_above_the_crossover_speed():
    from auv_mj.control.design import bandwidth_scale
    u_star = MODEL.crossover_speed
    assert bandwidth_scale(0.0, u_star) == bandwidth_scale(0.9 * u_star, u_star) == 1.0
    assert bandwidth_scale(3 * u_star, u_star) == pytest.approx(3.0)
    # the scaled observer is the continuous design at the scaled poles
    obs = ExtendedObserver(0.4, 0.2)
    obs.scale = 2.5
    obs.reset((0.0, 0.0, 0.0), t=0.0)
    obs.correct(0, 1.0, 0.2)
    L = correction_gain(0.2, [-1.0, -1.0, -0.5])
    assert (obs.p[0], obs.v[0], obs.d[0]) == pytest.approx(L, rel=1e-12)


def _flow_force(u, v, w):
    """The nominal drag and lift of the flow through the water (u, v, w) (N, body), written out
    here (not through the model's own inversion)."""
    m = MODEL
    return (m.X_uu * u * abs(u), m.Y_uv * abs(u) * v + m.Y_vv * v * abs(v),
            m.Z_uw * abs(u) * w + m.Z_ww * w * abs(w))


def _plant_force(**state):
    """The plant's own hydrodynamic force (N, body) at a flow state (hydro.base.FlowState names):
    the added mass's Kirchhoff term, lift and damping, from their reference kernels."""
    from auv_mj.hydro.added_mass import AddedMass
    from auv_mj.hydro.base import FlowState
    from auv_mj.hydro.damping import Damping
    from auv_mj.hydro.lift import Lift
    s = FlowState()
    for k, x in state.items():
        setattr(s, k, x)
    F = np.zeros(6)
    for eff in (AddedMass(P), Lift(P), Damping(P)):
        eff.add_wrench(s, F)
    return F[:3]


def _held_hull_in_a_current(r, lag_poles, scale=1.0, c=(0.2, 0.0, 0.0), T=120.0, dt=0.05,
                            wo=0.4, wd=0.2, told=None):
    """A hull held in place by its thrust and turning at r (rad/s) in a steady current c, its
    d^ from the paper's observer itself (poles -wo, -wo, -wd times `scale`) on exact fixes; the
    true force the nominal drag and lift written out here. The largest error of the flow
    estimate (lags at `lag_poles`, scaled by `told`, default `scale`) after 60 s, and its last
    flow speed."""
    from auv_mj.control.estimation import FlowEstimate
    from auv_mj.frames import body_to_ned, rot, rot_t
    m = MODEL
    obs = ExtendedObserver(wo, wd)
    obs.scale = scale
    obs.reset((0.0, 0.0, 0.0))
    fe = FlowEstimate(m, wd, lag_poles)
    psi, worst, a = math.pi, 0.0, None
    for n in range(int(T / dt)):
        t = n * dt
        R = body_to_ned(0.0, 0.0, psi)
        F = _flow_force(*rot_t(R, [-x for x in c]))
        if a is not None:
            obs.predict(a, dt)
            for i in range(3):
                obs.correct(i, 0.0, t)
        a = rot(R, [-f / mi for f, mi in zip(F, m.m_axis)])     # what holds the hull in place
        cur, u_r = fe.update(0.0, 0.0, psi, R, obs.v, obs.d, dt,
                             scale=scale if told is None else told)
        if t > 60.0:
            worst = max(worst, math.dist(cur, c))
        psi = wrap_scalar(psi + r * dt)
    return worst, u_r


def test_flow_estimate_reads_the_current_from_the_disturbance_also_while_the_hull_turns():
    poles = (0.4, 0.4, 0.2)
    err, u_r = _held_hull_in_a_current(0.0, poles)
    assert err < 1e-4 and u_r == pytest.approx(0.2, abs=1e-4)       # facing into it
    # turning slowly (the base heading drifting at 0.01 rad/s): d^ read with the attitude
    # through the observer's three poles, within a quarter of the current (through its
    # disturbance pole alone, as if d^ lagged by 1 / wd only: 0.33 m/s off; with the present
    # attitude more)
    assert _held_hull_in_a_current(0.01, poles)[0] < 0.05
    assert _held_hull_in_a_current(0.01, (0.2,))[0] > 0.2
    # in transit the observer runs faster (the bandwidth schedule): its lag is the scaled one
    # (read with the unscaled lag: 0.53 m/s off)
    assert _held_hull_in_a_current(0.03, poles, 2.76)[0] < 0.05
    assert _held_hull_in_a_current(0.03, poles, 2.76, told=1.0)[0] > 0.2


def test_rotation_force_is_what_the_plant_adds_to_the_observed_force_in_a_turn():
    """A hull in a steady turn through the water (nu_r constant, so the added mass's inertia
    does nothing) at 1 m/s in a current: the force the observer's d^ describes, M_axis a - the
    thrust = F_hydro + m_A a with a = omega x nu_r the hull's acceleration, from the plant's own
    effects (added-mass Kirchhoff term, lift, damping). Less the nominal model's rotation
    force, what is left is the drag and lift of the flow alone that flow_from_force inverts."""
    m = MODEL
    madd = [mi - m.m for mi in m.m_axis]
    for ur, vr, wr, q, r in ((1.0, -0.1, 0.0, 0.0, 0.25), (0.7, -0.3, 0.0, 0.0, 0.3),
                             (1.0, 0.0, 0.05, -0.1, 0.0), (0.2, 0.05, 0.0, 0.0, -0.05)):
        # (the ground velocity u, v, w does not enter)
        F = _plant_force(ur=ur, vr=vr, wr=wr, q=q, r=r, u=ur + 0.1, v=vr - 0.15, w=wr)
        a = np.cross([0.0, q, r], [ur, vr, wr])
        seen = F + np.array(madd) * a
        flow = np.array(_flow_force(ur, vr, wr))
        rest = seen - np.array(m.rotation_force(ur, vr, wr, q, r)) - flow
        # what the nominal model leaves out: Y_rr r|r|, Z_qq q|q|, the sway-yaw added mass's
        # Y_rdot r^2 in X (0.12 N at 0.25 rad/s)
        assert np.abs(rest).max() < 0.2, (ur, vr, q, r, rest)
        if abs(r) >= 0.25:                               # without it: 10 N of phantom sideslip
            assert np.abs(seen - flow).max() > 5.0


def test_flow_estimate_takes_the_fins_force_out_before_reading_the_flow():
    """In transit with the rudder and the stern plane over: their force is the actuators', not
    the flow's. The true force from the plant's own effects; d^ exact (straight and steady)."""
    from auv_mj.control.estimation import FlowEstimate
    from auv_mj.frames import body_to_ned, rot, rot_t
    m, dt, psi = MODEL, 0.05, 0.3
    R = body_to_ned(0.0, 0.0, psi)
    c = tuple(rot(R, (0.0, 0.2, 0.0)))                # across the hull (in transit the axial
    nu_r = (1.0, -0.05, 0.02)                         # part of c^ is the hull's own)
    v = [a + b for a, b in zip(rot(R, nu_r), c)]
    F = _plant_force(ur=nu_r[0], vr=nu_r[1], wr=nu_r[2], delta_r=0.2, delta_s=-0.15,
                     R=np.array(R).reshape(3, 3))
    d = rot(R, [f / mi for f, mi in zip(F, m.m_axis)])
    err = {}
    for fins in ((0.0, 0.0), (0.2, -0.15)):
        fe = FlowEstimate(m, 0.2, (0.4, 0.4, 0.2))
        for _ in range(int(60 / dt)):
            cur, _ = fe.update(0.0, 0.0, psi, R, v, d, dt, True, fins=fins)
        e = rot_t(R, [a - b for a, b in zip(cur, c)])
        err[fins] = math.hypot(e[1], e[2])           # across the hull (in transit, all it reads)
    # the rudder's 1.9 N read as sideslip: 0.05 m/s of phantom current
    assert err[(0.2, -0.15)] < 0.005 < 0.03 < err[(0.0, 0.0)], err



def test_flow_estimate_puts_back_the_lift_the_observer_was_told_as_thrust():
    """In transit the autopilot tells the observer the angle-of-attack lift as if it were
    thrust (its vertical actuator), so d^ lacks it: the flow estimate puts it back before
    reading the flow. The true force from the plant's own effects; d^ exact (straight and
    steady)."""
    from auv_mj.control.estimation import FlowEstimate
    from auv_mj.frames import body_to_ned, rot, rot_t
    m, dt, psi, theta = MODEL, 0.05, 0.3, 0.05
    R = body_to_ned(0.0, theta, psi)
    c = tuple(rot(R, (0.0, 0.2, 0.0)))
    nu_r = (1.0, -0.05, 0.05)
    v = [a + b for a, b in zip(rot(R, nu_r), c)]
    F = _plant_force(ur=nu_r[0], vr=nu_r[1], wr=nu_r[2], R=np.array(R).reshape(3, 3))
    lift = m.Z_uw * abs(nu_r[0]) * nu_r[2]                  # what the observer was told, N
    d = rot(R, [f / mi for f, mi in zip((F[0], F[1], F[2] - lift), m.m_axis)])
    err = {}
    for told in ((0.0, 0.0), (0.0, lift)):
        fe = FlowEstimate(m, 0.2, (0.4, 0.4, 0.2))
        for _ in range(int(60 / dt)):
            cur, _ = fe.update(0.0, theta, psi, R, v, d, dt, True, told=told)
        e = rot_t(R, [a - b for a, b in zip(cur, c)])
        err[told] = math.hypot(e[1], e[2])
    # without: the told lift (1.4 N at 0.05 rad) is missed, 0.04 m/s of phantom vertical flow
    assert err[(0.0, lift)] < 0.005 < 0.03 < err[(0.0, 0.0)], err


def test_flow_estimate_starts_the_forces_read_out_of_d_at_zero():
    """d^ starts at 0 (the observer starts at rest): a hull turning at the first reading has
    put none of its rotation's or its fins' force into it yet, so none is taken out. The first
    estimate is then what d^ = 0 says: no force, no flow through the water."""
    from auv_mj.control.estimation import FlowEstimate
    from auv_mj.frames import body_to_ned
    R = body_to_ned(0.0, 0.0, 0.3)
    v = (0.9, 0.3, 0.0)
    fe = FlowEstimate(MODEL, 0.2, (0.4, 0.4, 0.2))
    cur, u_r = fe.update(0.0, 0.0, 0.3, R, v, (0.0, 0.0, 0.0), 0.05, q=0.0, r=0.3,
                         fins=(0.2, 0.0))
    assert cur == pytest.approx(v, abs=1e-12) and u_r == pytest.approx(0.0, abs=1e-12)

def test_observer_is_matched_to_the_fix_noise_density():
    from auv_mj.control.design import DesignChoices, derive, fix_scale
    from auv_mj import runner, scenario
    # the shipped fixes are the reference; a noisier fix slows the observer by (r_ref / r)^(1/6),
    # r = sigma^2 / rate (the triple integrator's Kalman poles); a cleaner one never speeds it up
    assert fix_scale("position", (5.0, 0.05)) == 1.0 == fix_scale("position", None)
    assert fix_scale("position", (1.0, 0.15)) == pytest.approx(((0.05 ** 2 / 5) / 0.15 ** 2) ** (1 / 6))
    assert fix_scale("position", (50.0, 0.01)) == 1.0
    assert fix_scale("depth", (10.0, 0.04)) == pytest.approx(0.25 ** (1 / 6))
    g0 = derive(MODEL, DesignChoices(), 0.1, 0.1)
    g = derive(MODEL, DesignChoices(), 0.1, 0.1, 1.0, {"position": (1.0, 0.15)})
    k = ((0.05 ** 2 / 5) / 0.15 ** 2) ** (1 / 6)
    assert g.observer_poles == pytest.approx([k * p for p in g0.observer_poles])
    assert g.depth_observer_poles == g0.depth_observer_poles          # its own sensor, unchanged
    # the runner gives the autopilot the fixes as the scenario specifies them; its observer
    # corrects x, y and depth with their own poles
    sc = scenario.load("station_keeping", ["sensors.position.rate=1.0", "sensors.position.noise=0.15"])
    assert runner.fix_specs(sc)["position"] == (1.0, 0.15)
    pilot = runner.make_autopilot(sc, runner.ReferencePath([[0.0, 0.0, 10.0]]), np.random.default_rng(0))
    obs = pilot.observer
    assert obs.axis_poles[0] == obs.axis_poles[1] == pytest.approx(g.observer_poles)
    assert obs.axis_poles[2] == pytest.approx(g0.depth_observer_poles)
    real = scenario.load("station_keeping_usbl_dvl")
    d = real["sensors"]["dvl"]                  # the instruments' own models; the DVL's sheet
    assert runner.fix_specs(real) == {"velocity": (d["rate"], d["noise"], d["noise_per_speed"])}
    pilot = runner.make_autopilot(real, runner.ReferencePath([[0.0, 0.0, 10.0]]), np.random.default_rng(0))
    assert pilot.observer.axis_poles[0] == pytest.approx(g0.observer_poles)   # reference fixes
    assert pilot.current_filter is not None and pilot.current_filter.fix_var is None


def test_flow_estimate_across_the_hull_only_ignores_an_axial_residual():
    from auv_mj.control.estimation import FlowEstimate
    from auv_mj.frames import body_to_ned, rot
    m, dt = MODEL, 0.05
    R = body_to_ned(0.0, 0.0, 0.3)
    # a hull held still in a 0.2 m/s cross current, plus 2 N of axial force the drag model
    # leaves out (in a corner the added mass's -Y_vdot v r alone is that large)
    F = (-2.0, m.Y_vv * -0.2 * 0.2, 0.0)                 # body: the cross-flow drag of v_r = -0.2
    d = rot(R, [f / mi for f, mi in zip(F, m.m_axis)])
    c_true = rot(R, [0.0, 0.2, 0.0])
    for across, axial_expected in ((False, True), (True, False)):
        fe = FlowEstimate(m, 0.2)
        for _ in range(int(120 / dt)):
            cur, _ = fe.update(0.0, 0.0, 0.3, R, (0.0, 0.0, 0.0), d, dt, across)
        along = rot(R, [1.0, 0.0, 0.0])
        axial = sum(a * b for a, b in zip(cur, along))
        lateral = sum(a * b for a, b in zip(cur, c_true)) / 0.2
        # 2 N read as axial flow: sqrt(2 / |X_uu|) = 1.1 m/s of "current", and through the lift
        # term (Y_uv |u| v) that phantom flow also hides part of the cross current; across the
        # hull only: no axial current, the cross current as it is
        assert (abs(axial) > 0.5) == axial_expected, axial
        if across:
            assert lateral == pytest.approx(0.2, abs=0.01) and abs(axial) < 0.01
        else:
            assert lateral < 0.15


# --- current filter -------------------------------------------------------------------------
def _hull_force_ned(psi, w, r, rudder):
    """The nominal hull's acceleration (NED) at the velocity through the water w (NED), written
    out: axial drag, and across the hull lift, cross-flow drag, the yaw rate's and the rudder's
    force (the added mass's part of Y_ur u r is (m_y - m) u r)."""
    cp, sp = math.cos(psi), math.sin(psi)
    u, s = cp * w[0] + sp * w[1], -sp * w[0] + cp * w[1]
    X = P["X_uu"] * u * abs(u)
    Y = (P["Y_uv"] * abs(u) * s + P["Y_vv"] * abs(s) * s
         + (P["Y_ur"] + MODEL.m_axis[1] - P["m"]) * u * r + P["Y_uudr"] * u * u * rudder)
    ax, ay = X / MODEL.m_axis[0], Y / MODEL.m_axis[1]
    return cp * ax - sp * ay, sp * ax + cp * ay


def test_current_filter_model_is_the_nominal_hull_and_its_jacobian_is_exact():
    f = CurrentFilter(MODEL, 1e-5, 1e-8, 0.05 ** 2)
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.normal(0.0, 0.3, 6)
        psi, r, rudder = rng.uniform(-3, 3), rng.normal(0, 0.1), rng.normal(0, 0.1)
        a, G = np.empty(2), np.empty((2, 2))
        _hull_accel(x, psi, r, rudder, f._hp, a, G)
        w = (x[2] - x[4], x[3] - x[5])
        assert np.allclose(a, _hull_force_ned(psi, w, r, rudder), rtol=1e-12, atol=1e-15)
        for j in range(2):                      # d a / d (v - c), central differences
            h = 1e-6
            wp, wm = list(w), list(w)
            wp[j] += h
            wm[j] -= h
            col = (np.array(_hull_force_ned(psi, wp, r, rudder))
                   - np.array(_hull_force_ned(psi, wm, r, rudder))) / (2 * h)
            assert np.allclose(G[:, j], col, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_current_filter_finds_a_steady_current_from_the_thrust_that_holds_a_turning_hull(seed):
    """A hull held at rest in a 0.19 m/s current by the thrust its drag needs, its heading
    turning at 0.01 rad/s (the current's direction is seen from several headings: at one
    heading a flow across the hull and one along it can make nearly the same force), fixes of
    0.05 m at 5 Hz: the current within 0.015 m/s over the last 100 s of 300 s. A filter that
    stays at rest (no current) is 0.19 m/s off."""
    c, r, dt = (0.18, -0.07), 0.01, 0.05
    f = CurrentFilter(MODEL, 1e-5, 1e-8, 0.05 ** 2)
    f.reset((0.0, 0.0))
    rng = np.random.default_rng(seed)
    worst = 0.0
    for k in range(6000):
        psi = 0.4 + r * k * dt
        a_hull = _hull_force_ned(psi, (-c[0], -c[1]), r, 0.0)
        f.predict((-a_hull[0], -a_hull[1]), psi, r, 0.0, dt)
        if k % 4 == 3:
            f.correct(rng.normal(0.0, 0.05, 2))
        if k * dt >= 200.0:
            worst = max(worst, math.hypot(f.current[0] - c[0], f.current[1] - c[1]))
    assert worst < 0.015, worst


@pytest.mark.parametrize("seed", [0, 1])
def test_current_filter_finds_a_steady_current_from_a_dvls_velocities(seed):
    """As above, with no position fix but a DVL's velocity over ground (at rest: 0) of
    0.01 m/s sd at 5 Hz: the current within 0.015 m/s over the last 100 s; without them it
    does not find it."""
    c, r, dt = (0.18, -0.07), 0.01, 0.05
    worst = {}
    for mode in ("velocity", "none"):
        f = CurrentFilter(MODEL, 1e-5, 1e-8, None)
        f.reset((0.0, 0.0))
        rng = np.random.default_rng(seed)
        worst[mode] = 0.0
        for k in range(6000):
            psi = 0.4 + r * k * dt
            a_hull = _hull_force_ned(psi, (-c[0], -c[1]), r, 0.0)
            f.predict((-a_hull[0], -a_hull[1]), psi, r, 0.0, dt)
            if k % 4 == 3 and mode == "velocity":
                f.correct_velocity(rng.normal(0.0, 0.01, 2), 0.01 ** 2)
            if k * dt >= 200.0:
                worst[mode] = max(worst[mode], math.hypot(f.current[0] - c[0], f.current[1] - c[1]))
    assert worst["velocity"] < 0.015 < worst["none"], worst
    with pytest.raises(ValueError):                 # built without position fixes
        f.correct((0.0, 0.0))


def test_current_filter_refuses_non_positive_noise():
    with pytest.raises(ValueError):
        CurrentFilter(MODEL, 0.0, 1e-8, 0.01)
