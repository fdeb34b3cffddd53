"""Added mass: exact integration against (M_RB + M_A)^-1 tau, the lagged method's failure, and
C_A plus the lift remainders reproducing Prestero's combined coefficients."""

import numpy as np
import pytest

import auv_mj
from auv_mj.hydro import AddedMass, FlowState, Lift
from auv_mj.params import added_mass_matrix, load_params, rigid_body_matrix

WRENCHES = [
    [10, 2, -1, 0, 0.3, 0.5],
    [0, 5, 0, 0, 0, 0],          # pure sway: added mass > rigid mass
    [0, 0, -4, 0, 1.0, 0],       # heave and pitch, coupled through Z_qdot
    [-3, 1, 2, 0.05, -0.4, 0.2],
]


def initial_acceleration(veh, tau, dt):
    traj = veh.simulate(2 * dt, body_wrench=tau, dt=dt)
    return (traj.nu[1] - traj.nu[0]) / dt


@pytest.mark.parametrize("dt", [0.001, 0.01])
@pytest.mark.parametrize("tau", WRENCHES)
def test_initial_acceleration_is_exact(tau, dt):
    veh = auv_mj.Vehicle()
    M = rigid_body_matrix(veh.params) + added_mass_matrix(veh.params)
    expected = np.linalg.solve(M, tau)
    got = initial_acceleration(veh, tau, dt)
    # relative to the largest component: small components are coupled responses
    assert np.abs(got - expected).max() <= 1e-3 * np.abs(expected).max()


def test_lagged_added_mass_errs_at_once_and_then_diverges():
    tau = [0, 5, 0, 0, 0, 0]
    veh = auv_mj.Vehicle(added_mass="lagged")
    M_exact = rigid_body_matrix(veh.params) + added_mass_matrix(veh.params)
    expected = np.linalg.solve(M_exact, tau)
    got = initial_acceleration(veh, tau, 0.001)
    # the first step sees no added mass at all: M_RB^-1 tau instead of (M_RB + M_A)^-1 tau
    rigid_only = np.linalg.solve(rigid_body_matrix(veh.params), tau)
    assert got[1] == pytest.approx(rigid_only[1], rel=1e-6)
    assert got[1] > 2 * expected[1]
    with pytest.raises(auv_mj.errors.Diverged):
        veh.simulate(2.0, body_wrench=tau, dt=0.002)
    # the exact method on the same case stays bounded and near the analytic start
    traj = auv_mj.Vehicle().simulate(2.0, body_wrench=tau, dt=0.002)
    assert np.all(np.abs(traj.nu[:, 1]) < 0.2)


def wrench(effect, **vel):
    s = FlowState()
    for k, v in vel.items():
        setattr(s, k, v)
    out = np.zeros(6)
    effect.add_wrench(s, out)
    return out


def product_coefficient(effects, axis, a, b):
    """Coefficient of the product a*b in wrench component `axis`, by finite evaluation."""
    names = {"u": "ur", "v": "vr", "w": "wr", "p": "p", "q": "q", "r": "r"}
    total = 0.0
    for eff in effects:
        both = wrench(eff, **{names[a]: 1.0, names[b]: 1.0})
        only_a = wrench(eff, **{names[a]: 1.0})
        only_b = wrench(eff, **{names[b]: 1.0})
        total += (both - only_a - only_b)[axis]
    return total


COMBINED = {  # Prestero 2001 combined coefficients: (axis, velocity pair) -> table name
    (1, "u", "v"): "Y_uv", (2, "u", "w"): "Z_uw", (1, "u", "r"): "Y_ur", (2, "u", "q"): "Z_uq",
    (4, "u", "w"): "M_uw", (5, "u", "v"): "N_uv", (4, "u", "q"): "M_uq", (5, "u", "r"): "N_ur",
}


@pytest.mark.parametrize("key", list(COMBINED))
def test_kirchhoff_plus_lift_remainder_reproduces_prestero_combined(key):
    p = load_params()
    axis, a, b = key
    got = product_coefficient([AddedMass(p), Lift(p)], axis, a, b)
    assert got == pytest.approx(p[COMBINED[key]], abs=1e-12)


def test_munk_moment_comes_from_added_mass_alone():
    p = load_params()
    munk = product_coefficient([AddedMass(p)], 4, "u", "w")
    assert munk == pytest.approx(-(p["Z_wdot"] - p["X_udot"]), rel=1e-12)   # 34.57
    assert munk == pytest.approx(34.57, abs=1e-9)
    assert product_coefficient([Lift(p)], 4, "u", "w") == pytest.approx(-10.57, abs=1e-9)


def test_added_mass_wrench_does_no_work():
    """-C_A(nu) nu is orthogonal to nu (C_A skew-symmetric): it cannot change the energy."""
    p = load_params()
    rng = np.random.default_rng(3)
    for _ in range(20):
        nu = rng.normal(size=6)
        tau = wrench(AddedMass(p), ur=nu[0], vr=nu[1], wr=nu[2], p=nu[3], q=nu[4], r=nu[5])
        assert abs(tau @ nu) < 1e-12 * (1 + np.abs(tau).max())
