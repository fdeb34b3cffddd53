"""The MuJoCo vehicle against an independent Fossen reference, and the reference against theory.

Two groups of tests live here:

* ``test_reference_*``: the reference model (``tests/reference/fossen.py``, pure numpy/scipy,
  no ``auv_mj`` import) checked against analytic facts, so that it can be trusted as a yardstick.
  Run them alone with ``pytest tests/test_fossen_reference.py -k reference_``.
* ``test_vehicle_*``: ``auv_mj.Vehicle.simulate`` against the reference on the same scenario.
  Acceptance criterion (project: "within 1 % of the motion's range over 60 s"): for every channel
  of eta = [x, y, z, phi, theta, psi] and nu = [u, v, w, p, q, r],

      max_t |vehicle - reference| <= 1 % * (max - min of the reference channel) + 1e-4

  The 1e-4 (m, rad, m/s or rad/s) floor only matters for channels that (nearly) do not move,
  e.g. y in a vertical-plane case, where the reference is exactly 0 and the vehicle should be
  numerically 0. Angles are compared through their wrapped difference; an angle's range is taken
  on the unwrapped reference series and capped at 2 pi (a heading that turns five circles does
  not license a 0.3 rad error). The quaternion output is also checked: its geodesic angle to the
  reference attitude must be within 1 % of the largest Euler-angle range (capped) + 1e-4.

Budget. A first-order (semi-implicit Euler, MuJoCo's default) discretisation of these same
equations at dt = 0.002 s uses 0.1-0.9 of this tolerance on these cases (RK4 at the same dt:
< 0.001), while plausible modelling mistakes (Prestero's combined lift applied on top of C_A, a
missing C_A, inertia about the CG instead of the CB, wrong sign of the sway-yaw added mass, C_RB
without r_g, ignoring omega x v_c in a current, ...) exceed it by 5x to 4000x. A failure is
therefore a real disagreement, in the physics or from a too-coarse integrator, never noise. To
tell the two apart, rerun the case with dt halved: a discretisation error halves (first-order
integrator), a physics error does not.

Reviewers can try cases that are not in the repo: ``random_case(rng)`` draws a scenario, and
``FOSSEN_EXTRA_SEEDS=11,42 pytest tests/test_fossen_reference.py -k random`` adds seeds.
"""

from __future__ import annotations

import importlib
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.reference.fossen import (  # noqa: E402
    FossenModel,
    added_mass,
    coriolis_added,
    coriolis_rb,
    coriolis_rb_newton_euler,
    euler_to_quat,
    fin_angles,
    lift_remainders,
    load_params,
    quat_to_euler,
    quat_to_rot,
    restoring_force,

    simulate_reference,
    wrap_angle,
)

DT = 0.002            # vehicle time step (s)
REL_TOL = 0.01        # 1 % of the channel's range
ABS_FLOOR = 1e-4      # m, rad, m/s, rad/s
CHANNELS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
ANGLES = slice(3, 6)  # angle columns of the 12-channel [eta, nu] array


# ============================================================================ scenarios

@dataclass
class Case:
    T: float
    body_wrench: list[float]
    eta0: list[float] = field(default_factory=lambda: [0.0] * 6)
    nu0: list[float] = field(default_factory=lambda: [0.0] * 6)
    fins: list[float] = field(default_factory=lambda: [0.0] * 4)
    current: list[float] | None = None
    params: dict[str, float] = field(default_factory=dict)
    dt: float = DT


def random_case(rng: np.random.Generator) -> Case:
    """A random but sensible scenario: cruise-range thrust, small side forces and moments, fins
    within +-0.1 rad (below the 0.237 rad limit), buoyancy offset +-1 N, moderate initial speed
    and attitude, and in half of the cases a current of up to 0.3 m/s. 20 s keeps the open-loop
    unstable pitch/yaw modes bounded (a 20 s turn at these loads is a physically sensible
    manoeuvre; 60 s can end in a tight spiral)."""
    u = rng.uniform
    return Case(
        T=20.0,
        body_wrench=[u(0, 8), u(-1, 1), u(-1, 1), u(-0.05, 0.05), u(-0.2, 0.2), u(-0.2, 0.2)],
        eta0=[u(-1, 1), u(-1, 1), u(-1, 1), u(-0.3, 0.3), u(-0.3, 0.3), u(-np.pi, np.pi)],
        nu0=[u(0, 1.5), u(-0.1, 0.1), u(-0.1, 0.1), u(-0.1, 0.1), u(-0.05, 0.05), u(-0.05, 0.05)],
        fins=[u(-0.1, 0.1) for _ in range(4)],
        current=[u(-0.3, 0.3), u(-0.3, 0.3), u(-0.05, 0.05)] if rng.random() < 0.5 else None,
        params={"B_minus_W": u(-1, 1)},
    )


CASES = {
    # (a) coupled 6-DOF wrench from rest. The open-loop vehicle accelerates to ~1.4 m/s, the yaw
    # instability turns it into a tight turn with a bounded pitch/heave limit cycle; 60 s is the
    # acceptance window and the motion stays bounded (|theta| < 0.6 rad, u in [0, 1.5] m/s).
    # This is the hardest case for a first-order integrator: at dt = 2 ms the vehicle's error
    # reaches 1.12x the budget after 40 s (2.24x at 4 ms, 0.56x at 1 ms: proportional to dt, so
    # discretisation, not physics; with integrator="rk4" it is ~1000x below). It runs at 1 ms.
    "a_coupled_wrench": Case(T=60.0, body_wrench=[10.0, 2.0, -1.0, 0.0, 0.3, 0.5], dt=0.001),
    # (a') the same kind of load, ~10x smaller: a gentle 60 s turn near 0.9 m/s.
    "a_small_wrench": Case(T=60.0, body_wrench=[3.0, 0.2, -0.1, 0.0, 0.03, 0.05]),
    # (b) buoyancy release from rest, pitched 0.3 rad: rises ~7 m in 60 s while the pitch
    # pendulum (zg below CB) swings and the tilted buoyancy drives a little surge.
    "b_buoyancy_release": Case(T=60.0, body_wrench=[0.0] * 6, eta0=[0, 0, 0, 0, 0.3, 0],
                               params={"B_minus_W": 2.0}),
    # (c) free decay from an initial velocity and 0.3 rad roll. 10 s: surge decays from 1 m/s to
    # ~0 as the yaw instability turns the hull broadside; later the hull drifts backwards, where
    # Prestero's forward-flight lift coefficients are not meaningful. Nine roll periods (1.12 s,
    # almost undamped: K_pp is tiny) make this the most integrator-sensitive case.
    "c_free_decay": Case(T=10.0, body_wrench=[0.0] * 6, eta0=[0, 0, 0, 0.3, 0, 0],
                         nu0=[1.0, 0.2, -0.1, 0.1, 0.05, -0.05]),
}

FIN_CASES = {
    # (d) rudder and stern planes at 1.5 m/s with cruise thrust (X = -X_uu u^2 = 3.65 N);
    # unequal pair deflections check that each pair acts through its mean (0.1 and -0.05 rad).
    "d_fins_differential": Case(T=10.0, body_wrench=[3.65, 0, 0, 0, 0, 0], nu0=[1.5, 0, 0, 0, 0, 0],
                                fins=[0.12, 0.08, -0.06, -0.04]),
    # (d') commanded beyond the 0.237 rad limit: every fin saturates. Both fins of a pair are
    # equal, so "clip each fin then average" and "average then clip" agree.
    "d_fins_saturated": Case(T=10.0, body_wrench=[3.65, 0, 0, 0, 0, 0], nu0=[1.5, 0, 0, 0, 0, 0],
                             fins=[0.3, 0.3, -0.3, -0.3]),
}

CURRENT_CASES = {
    # (e) a constant 0.5 m/s current (mostly horizontal, slightly downward) with a wrench and a
    # pitched, rotated start: the hull starts at rest over ground, i.e. in a 0.5 m/s cross-flow,
    # and turns, so omega x v_c and the R^T rotation of the current both matter.
    "e_current": Case(T=60.0, body_wrench=[4.0, 0.5, 0.3, 0.0, 0.0, 0.1],
                      eta0=[0, 0, 0, 0, 0.1, 1.0], current=[0.3, -0.4, 0.02]),
}


# ============================================================================ comparison helpers

def _reference(case: Case, t_eval=None):
    return simulate_reference(case.T, case.body_wrench, case.eta0, case.nu0, fins=case.fins,
                              current=case.current, params=case.params, t_eval=t_eval)


def _vehicle(case: Case):
    auv_mj = importlib.import_module("auv_mj")  # errors (not skips) if the vehicle is missing
    veh = auv_mj.Vehicle(params=dict(case.params))
    return veh.simulate(case.T, body_wrench=list(case.body_wrench), eta0=list(case.eta0),
                        nu0=list(case.nu0), dt=case.dt, fins=list(case.fins), current=case.current)


def _quat_angle(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Geodesic angle between rows of two quaternion arrays (sign-insensitive)."""
    qa = qa / np.linalg.norm(qa, axis=1, keepdims=True)
    qb = qb / np.linalg.norm(qb, axis=1, keepdims=True)
    dot = np.clip(np.abs(np.sum(qa * qb, axis=1)), 0.0, 1.0)
    return 2.0 * np.arccos(dot)


def assert_matches_reference(case: Case) -> None:
    traj = _vehicle(case)
    t = np.asarray(traj.t, dtype=float)
    n = len(t)
    assert t.ndim == 1 and n >= 2 and np.all(np.diff(t) > 0), "traj.t must be increasing (N,)"
    assert abs(t[0]) < 1e-9, f"traj.t must start at 0, got {t[0]}"
    assert abs(t[-1] - case.T) <= case.dt + 1e-9, f"traj.t must end at T={case.T}, got {t[-1]}"
    veh_eta = np.asarray(traj.eta, dtype=float)
    veh_nu = np.asarray(traj.nu, dtype=float)
    veh_quat = np.asarray(traj.quat, dtype=float)
    assert veh_eta.shape == (n, 6) and veh_nu.shape == (n, 6) and veh_quat.shape == (n, 4)

    ref = _reference(case, t_eval=t)
    A = np.concatenate([ref.eta, ref.nu], axis=1)
    B = np.concatenate([veh_eta, veh_nu], axis=1)
    assert np.all(np.isfinite(B)), "vehicle trajectory contains non-finite values"

    err = np.abs(B - A)
    err[:, ANGLES] = np.abs(wrap_angle(B[:, ANGLES] - A[:, ANGLES]))
    A_unwrapped = A.copy()
    A_unwrapped[:, ANGLES] = np.unwrap(A[:, ANGLES], axis=0)
    span = A_unwrapped.max(axis=0) - A_unwrapped.min(axis=0)
    span[ANGLES] = np.minimum(span[ANGLES], 2 * np.pi)
    tol = REL_TOL * span + ABS_FLOOR
    max_err = err.max(axis=0)
    t_worst = t[err.argmax(axis=0)]

    q_err = _quat_angle(veh_quat, ref.quat)
    q_tol = REL_TOL * span[ANGLES].max() + ABS_FLOOR

    lines = [f"{'channel':>8} {'max err':>11} {'tol':>11} {'ratio':>7} {'at t':>7} {'range':>10}"]
    for i, name in enumerate(CHANNELS):
        flag = "  <-- FAIL" if max_err[i] > tol[i] else ""
        lines.append(f"{name:>8} {max_err[i]:11.3e} {tol[i]:11.3e} {max_err[i] / tol[i]:7.3f} "
                     f"{t_worst[i]:7.2f} {span[i]:10.4g}{flag}")
    flag = "  <-- FAIL" if q_err.max() > q_tol else ""
    lines.append(f"{'quat':>8} {q_err.max():11.3e} {q_tol:11.3e} {q_err.max() / q_tol:7.3f} "
                 f"{t[q_err.argmax()]:7.2f} {'':>10}{flag}")
    if not (bool(np.all(max_err <= tol)) and bool(q_err.max() <= q_tol)):
        pytest.fail("vehicle deviates from the Fossen reference by more than 1 % of range:\n"
                    + "\n".join(lines), pytrace=False)


# ============================================================================ vehicle vs reference

@pytest.mark.parametrize("name", list(CASES))
def test_vehicle_matches_reference(name):
    """(a) coupled wrench, (b) buoyancy release, (c) free decay."""
    assert_matches_reference(CASES[name])


@pytest.mark.parametrize("name", list(FIN_CASES))
def test_vehicle_fins_match_reference(name):
    """(d) rudder and stern-plane deflections at speed."""
    assert_matches_reference(FIN_CASES[name])


@pytest.mark.parametrize("name", list(CURRENT_CASES))
def test_vehicle_in_current_matches_reference(name):
    """(e) constant NED current."""
    assert_matches_reference(CURRENT_CASES[name])


def _seeds():
    extra = os.environ.get("FOSSEN_EXTRA_SEEDS", "")
    return [0, 1, 2] + [int(s) for s in extra.split(",") if s.strip()]


@pytest.mark.parametrize("seed", _seeds())
def test_vehicle_random_case_matches_reference(seed):
    """Seeded random scenarios (see ``random_case``)."""
    assert_matches_reference(random_case(np.random.default_rng(seed)))


# ============================================================================ reference vs theory

P = load_params()
W = P["m"] * P["g"]


def _mass_matrix_by_hand(p):
    """M_RB + M_A written out entry by entry (Fossen 2021, eq. 3.44 with r_g = (xg, yg, zg),
    and M_A = -[added-mass derivatives])."""
    m, xg, yg, zg = p["m"], p["xg"], p["yg"], p["zg"]
    M_RB = np.array([
        [m, 0, 0, 0, m * zg, -m * yg],
        [0, m, 0, -m * zg, 0, m * xg],
        [0, 0, m, m * yg, -m * xg, 0],
        [0, -m * zg, m * yg, p["Ixx"], 0, 0],
        [m * zg, 0, -m * xg, 0, p["Iyy"], 0],
        [-m * yg, m * xg, 0, 0, 0, p["Izz"]],
    ])
    M_A = np.array([
        [-p["X_udot"], 0, 0, 0, 0, 0],
        [0, -p["Y_vdot"], 0, 0, 0, -p["Y_rdot"]],
        [0, 0, -p["Z_wdot"], 0, -p["Z_qdot"], 0],
        [0, 0, 0, -p["K_pdot"], 0, 0],
        [0, 0, -p["M_wdot"], 0, -p["M_qdot"], 0],
        [0, -p["N_vdot"], 0, 0, 0, -p["N_rdot"]],
    ])
    return M_RB + M_A


def _g_fossen(p, phi, theta):
    """Fossen's closed-form restoring vector g(eta) for r_b = 0 (left-hand side)."""
    Wt = p["m"] * p["g"]
    B = Wt + p["B_minus_W"]
    xg, yg, zg = p["xg"], p["yg"], p["zg"]
    c, s = np.cos, np.sin
    return np.array([
        (Wt - B) * s(theta),
        -(Wt - B) * c(theta) * s(phi),
        -(Wt - B) * c(theta) * c(phi),
        -yg * Wt * c(theta) * c(phi) + zg * Wt * c(theta) * s(phi),
        zg * Wt * s(theta) + xg * Wt * c(theta) * c(phi),
        -xg * Wt * c(theta) * s(phi) - yg * Wt * s(theta),
    ])


def _initial_acceleration(case: Case, h=1e-4):
    """nu_dot(0) from the integrated trajectory: (4 nu(h) - nu(2h) - 3 nu(0)) / (2h), O(h^2)."""
    ref = _reference(case, t_eval=[0.0, h, 2 * h])
    return (4 * ref.nu[1] - ref.nu[2] - 3 * ref.nu[0]) / (2 * h)


def test_reference_mass_matrix_matches_table():
    model = FossenModel()
    np.testing.assert_allclose(model.M, _mass_matrix_by_hand(P), rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.M, model.M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(model.M) > 0)


@pytest.mark.parametrize("tau, eta0, dB", [
    ([10.0, 2.0, -1.0, 0.05, 0.3, 0.5], [0, 0, 0, 0, 0, 0], 0.0),
    ([0.0] * 6, [0, 0, 0, 0, 0, 0], 2.0),
    ([3.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1, 2, 3, 0.3, -0.2, 2.0], -1.5),
])
def test_reference_initial_acceleration_from_rest(tau, eta0, dB):
    """From rest nu_dot(0) = (M_RB + M_A)^-1 (tau - g(eta0)) (all velocity terms vanish)."""
    p = load_params({"B_minus_W": dB})
    expected = np.linalg.solve(_mass_matrix_by_hand(p), np.array(tau) - _g_fossen(p, eta0[3], eta0[4]))
    got = _initial_acceleration(Case(T=2e-3, body_wrench=tau, eta0=eta0, params={"B_minus_W": dB}))
    np.testing.assert_allclose(got, expected, rtol=1e-5, atol=1e-8)


def test_reference_restoring_matches_fossen_closed_form():
    rng = np.random.default_rng(3)
    for dB in (0.0, 2.0, -3.0):
        p = load_params({"B_minus_W": dB, "xg": 0.01, "yg": -0.005})  # exercise every term
        for _ in range(20):
            phi, theta, psi = rng.uniform(-np.pi, np.pi), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi)
            R = quat_to_rot(euler_to_quat(phi, theta, psi))
            np.testing.assert_allclose(restoring_force(p, R), -_g_fossen(p, phi, theta), atol=1e-10)


def test_reference_rotation_conventions():
    rng = np.random.default_rng(4)
    for _ in range(50):
        phi, theta, psi = rng.uniform(-np.pi, np.pi), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi)
        c, s = np.cos, np.sin
        Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
        Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
        Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
        q = euler_to_quat(phi, theta, psi)
        np.testing.assert_allclose(quat_to_rot(q), Rz @ Ry @ Rx, atol=1e-12)
        np.testing.assert_allclose(quat_to_euler(q), [phi, theta, psi], atol=1e-9)


def test_reference_coriolis_forms_agree_and_do_no_work():
    rng = np.random.default_rng(5)
    p = load_params({"xg": 0.02, "yg": -0.01})  # a general CG, not only the table's
    MA = added_mass(p)
    for _ in range(20):
        nu = rng.normal(size=6)
        C_RB = coriolis_rb(p, nu)
        np.testing.assert_allclose(C_RB @ nu, coriolis_rb_newton_euler(p, nu), atol=1e-12)
        np.testing.assert_allclose(C_RB, -C_RB.T, atol=1e-12)
        C_A = coriolis_added(MA, nu)
        np.testing.assert_allclose(C_A, -C_A.T, atol=1e-12)
        assert abs(nu @ C_RB @ nu) < 1e-12 and abs(nu @ C_A @ nu) < 1e-12


def test_reference_lift_remainders():
    """Remainders with the default table, and C_A + remainder = Prestero's combined coefficient."""
    rem = lift_remainders(P)
    expected = {"Y_uv": -28.6, "Z_uw": -28.6, "Y_ur": 6.15, "Z_uq": -6.15,
                "M_uw": -10.57, "M_uq": -3.93, "N_uv": 10.57, "N_ur": -3.93}
    for k, v in expected.items():
        assert rem[k] == pytest.approx(v, abs=1e-9), k

    # Total u*x coefficient of -C_A(nu) nu + lift, from a mixed second difference:
    # f(u, x) - f(u, 0) - f(0, x) + f(0, 0) = coeff * u * x for a force bilinear in (u, x).
    model = FossenModel(effects={"damping": False, "fins": False})
    idx = {"v": 1, "w": 2, "q": 4, "r": 5}
    comp = {"Y": 1, "Z": 2, "M": 4, "N": 5}
    u, x = 0.7, 0.3
    for name in expected:
        force, _, partner = name.partition("_u")
        def f(uu, xx):
            nu = np.zeros(6)
            nu[0], nu[idx[partner]] = uu, xx
            return model.hydro_force(nu)[comp[force]]
        coeff = (f(u, x) - f(u, 0) - f(0, x) + f(0, 0)) / (u * x)
        assert coeff == pytest.approx(P[name], abs=1e-9), f"{name}: C_A + lift = {coeff}, table {P[name]}"


def test_reference_fin_angles():
    fm = P["fin_max"]
    assert fin_angles(P, [0.1, 0.05, -0.02, 0.04]) == pytest.approx((0.075, 0.01))
    assert fin_angles(P, [1.0, 1.0, -1.0, -1.0]) == pytest.approx((fm, -fm))
    assert fin_angles(P, [0.1, -0.1, 0.2, -0.2]) == pytest.approx((0.0, 0.0))


def test_reference_kinetic_energy_conserved_without_dissipation():
    """With damping, lift, fins and restoring off, tau = 0 and no current, only the (skew-
    symmetric) C_RB and C_A remain, so 1/2 nu^T (M_RB + M_A) nu is constant."""
    ref = simulate_reference(60.0, [0.0] * 6, [0, 0, 0, 0.3, 0, 0], [1.0, 0.2, -0.1, 0.1, 0.05, -0.05],
                             effects={"damping": False, "lift": False, "fins": False, "restoring": False})
    ke = ref.model.kinetic_energy(ref.nu)
    assert np.abs(ke - ke[0]).max() / ke[0] < 1e-8
    # ... and the motion is far from trivial (energy is exchanged between the channels).
    assert np.ptp(ref.nu[:, 0]) > 1.0 and np.ptp(ref.nu[:, 3]) > 1.0


def test_reference_kinetic_energy_decreases_with_damping_only():
    ref = simulate_reference(30.0, [0.0] * 6, [0, 0, 0, 0.3, 0, 0], [1.0, 0.2, -0.1, 0.1, 0.05, -0.05],
                             effects={"lift": False, "fins": False, "restoring": False})
    ke = ref.model.kinetic_energy(ref.nu)
    # (the cross terms Y_rr r|r|, Z_qq, M_ww, N_vv could in principle do positive work; in this
    # case, as in any sensible drag model, the total drag power stays negative)
    assert np.all(np.diff(ke) <= 1e-9 * ke[0]) and ke[-1] < 0.5 * ke[0]


def test_reference_surge_closed_form():
    """With zg = 0 pure surge decouples: (m - X_udot) u_dot = X + X_uu u^2, solved by
    u = U tanh(t/tc), x = U tc ln cosh(t/tc), U = sqrt(-X/X_uu), tc = (m - X_udot) / (-X_uu U)."""
    X = 4.0
    ref = simulate_reference(30.0, [X, 0, 0, 0, 0, 0], [0] * 6, [0] * 6, params={"zg": 0.0})
    U = np.sqrt(-X / P["X_uu"])
    tc = (P["m"] - P["X_udot"]) / (-P["X_uu"] * U)
    np.testing.assert_allclose(ref.nu[:, 0], U * np.tanh(ref.t / tc), atol=1e-8)
    np.testing.assert_allclose(ref.eta[:, 0], U * tc * np.log(np.cosh(ref.t / tc)), atol=1e-7)
    assert np.abs(ref.nu[:, 1:]).max() < 1e-12 and np.abs(ref.eta[:, 1:]).max() < 1e-12


@pytest.mark.parametrize("axis", [3, 4])
def test_reference_small_roll_pitch_period(axis):
    """Small-amplitude hydrostatic pendulum (zg below CB): omega^2 = W zg [(M_RB+M_A)^-1]_ii,
    which includes the roll-sway and pitch-surge/heave inertial coupling."""
    omega = np.sqrt(W * P["zg"] * np.linalg.inv(_mass_matrix_by_hand(P))[axis, axis])
    period = 2 * np.pi / omega
    eta0 = [0.0] * 6
    eta0[axis] = 0.01
    ref = simulate_reference(5 * period, [0.0] * 6, eta0, [0.0] * 6,
                             effects={"damping": False, "lift": False},
                             t_eval=np.linspace(0, 5 * period, 20001))
    a = ref.eta[:, axis]
    k = np.where(np.diff(np.sign(a)) != 0)[0]
    crossings = ref.t[k] - a[k] * (ref.t[k + 1] - ref.t[k]) / (a[k + 1] - a[k])
    assert len(crossings) >= 8
    np.testing.assert_allclose(2 * np.diff(crossings), period, rtol=1e-4)


def test_reference_current_is_galilean():
    """In a constant, uniform current the motion relative to the water is the still-water
    motion: eta_c(t) = eta_0(t) + [v_c t; 0] and nu_c(t) = nu_0(t) + [R(t)^T v_c; 0] when
    the still-water run starts with nu0 - [R0^T v_c; 0]."""
    vc = np.array([0.3, -0.4, 0.05])
    eta0 = [1.0, 2.0, 3.0, 0.2, 0.1, 1.0]
    nu0 = np.array([0.8, 0.1, 0.0, 0.05, -0.02, 0.1])
    tau, fins = [4.0, 0.5, 0.3, 0.0, 0.05, 0.1], [0.05, 0.05, -0.03, -0.03]
    R0 = quat_to_rot(euler_to_quat(*eta0[3:]))
    with_c = simulate_reference(20.0, tau, eta0, nu0, fins=fins, current=vc)
    still = simulate_reference(20.0, tau, eta0, nu0 - np.r_[R0.T @ vc, 0, 0, 0], fins=fins)
    np.testing.assert_allclose(with_c.eta[:, :3], still.eta[:, :3] + np.outer(still.t, vc), atol=1e-7)
    np.testing.assert_allclose(with_c.quat, still.quat, atol=1e-8)
    vc_body = np.einsum("nji,j->ni", np.array([quat_to_rot(q) for q in still.quat]), vc)
    np.testing.assert_allclose(with_c.nu, still.nu + np.c_[vc_body, np.zeros((len(still.t), 3))], atol=1e-7)
    assert np.ptp(still.eta[:, 5]) > 1.0  # it turns, so the body-frame current really rotates


def test_reference_output_conventions_and_convergence():
    case = CASES["a_coupled_wrench"]
    ref = simulate_reference(20.0, case.body_wrench, case.eta0, case.nu0)
    np.testing.assert_allclose(np.linalg.norm(ref.quat, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(quat_to_euler(ref.quat), ref.eta[:, 3:], atol=1e-12)
    assert np.all(ref.eta[:, 3:] > -np.pi) and np.all(ref.eta[:, 3:] <= np.pi)
    tight = simulate_reference(20.0, case.body_wrench, case.eta0, case.nu0, rtol=1e-12, atol=1e-14)
    # integration error far below the comparison tolerance (which is ~1e-3 .. 1e-1 here)
    assert np.abs(tight.nu - ref.nu).max() < 1e-6
    assert np.abs(tight.eta[:, :3] - ref.eta[:, :3]).max() < 1e-6


def test_reference_params_override():
    assert load_params({"B_minus_W": 2.0})["B_minus_W"] == 2.0
    with pytest.raises(KeyError):
        load_params({"B_minus_w": 2.0})
    with pytest.raises(KeyError):
        FossenModel(effects={"dampng": False})
