"""Invariants: energy without dissipation, rest stays rest, mirror symmetry, determinism."""

import numpy as np

import auv_mj
from auv_mj.params import added_mass_matrix, rigid_body_matrix


def test_kinetic_energy_is_conserved_without_damping_lift_or_restoring():
    veh = auv_mj.Vehicle(effects={"damping": False, "lift": False, "restoring": False})
    M = rigid_body_matrix(veh.params) + added_mass_matrix(veh.params)
    traj = veh.simulate(30.0, nu0=[1.0, 0.2, -0.1, 0.3, 0.1, -0.15], dt=0.0025, integrator="rk4")
    E = 0.5 * np.einsum("ni,ij,nj->n", traj.nu, M, traj.nu)
    assert np.abs(E / E[0] - 1).max() < 1e-6
    # and the motion is not trivial: the Munk moment keeps exchanging energy between axes
    assert np.ptp(traj.nu[:, 4]) > 0.05


def test_neutral_vehicle_at_rest_stays_put():
    traj = auv_mj.Vehicle().simulate(60.0, eta0=[3, -2, 10, 0, 0, 0.7], dt=0.01)
    assert np.abs(traj.eta[:, 0:3] - [3, -2, 10]).max() < 1e-9
    assert np.abs(traj.eta[:, 3:6] - [0, 0, 0.7]).max() < 1e-9
    assert np.abs(traj.nu).max() < 1e-9


MIRROR = np.array([1, -1, 1, -1, 1, -1.0])   # reflection in the vehicle's x-z plane


def test_mirror_symmetric_inputs_give_mirror_symmetric_motion():
    veh = auv_mj.Vehicle(params={"B_minus_W": 0.5})
    tau = np.array([8.0, 1.5, -0.5, 0.02, 0.2, 0.3])
    nu0 = np.array([1.0, 0.1, 0.05, 0.02, -0.01, 0.03])
    fins = np.array([0.05, 0.07, -0.03, -0.02])
    a = veh.simulate(10.0, body_wrench=tau, nu0=nu0, fins=fins, dt=0.005)
    b = veh.simulate(10.0, body_wrench=MIRROR * tau, nu0=MIRROR * nu0, fins=[-0.05, -0.07, -0.03, -0.02], dt=0.005)
    scale = np.abs(a.nu).max()
    np.testing.assert_allclose(b.nu, a.nu * MIRROR, atol=1e-9 * scale)
    np.testing.assert_allclose(b.eta, a.eta * MIRROR, atol=1e-9 * np.abs(a.eta).max())
    assert np.abs(a.nu[:, 1]).max() > 0.01     # the case does move sideways


def test_same_inputs_same_run_bit_for_bit():
    veh = auv_mj.Vehicle()
    cur = lambda: auv_mj.hydro.OceanCurrent("gauss_markov", mean=[0.2, 0, 0], sigma=0.05, seed=7)  # noqa: E731
    a = veh.simulate(5.0, body_wrench=[5, 1, 0, 0, 0, 0.1], current=cur())
    b = veh.simulate(5.0, body_wrench=[5, 1, 0, 0, 0, 0.1], current=cur())
    assert np.array_equal(a.nu, b.nu) and np.array_equal(a.eta, b.eta)


def test_vehicle_drifts_with_a_constant_current():
    """A neutral vehicle in a constant current ends up moving with the water. Quadratic drag
    alone closes the last of the slip only like 1/t, so linear damping is added to make the
    approach exponential (time constants of about a second)."""
    veh = auv_mj.Vehicle(params={"X_u": -30.0, "Y_v": -60.0, "Z_w": -60.0, "N_r": -5.0, "M_q": -5.0})
    traj = veh.simulate(30.0, current=[0.3, -0.2, 0.0], dt=0.01)
    vel_ned = np.gradient(traj.eta[:, 0:3], traj.t, axis=0)[-1]
    np.testing.assert_allclose(vel_ned, [0.3, -0.2, 0.0], atol=2e-3)
