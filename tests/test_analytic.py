"""Analytic results: terminal speeds, initial accelerations and hydrostatic periods."""

import numpy as np
import pytest

import auv_mj
from auv_mj.params import added_mass_matrix, rigid_body_matrix


def test_surge_terminal_speed():
    # The full model is open-loop unstable in pitch and yaw at speed (Prestero says so): a
    # rounding-level w or v grows through the Munk moment within ~20 s at 2.5 m/s. Switch the
    # pitch and yaw couplings off: the CG offset, the Munk moment (Z_wdot = Y_vdot = X_udot)
    # and the lift; pure surge then stays pure surge and the 1-D result applies.
    veh = auv_mj.Vehicle(params={"zg": 0.0, "Z_wdot": -0.93, "Y_vdot": -0.93},
                         effects={"lift": False})
    F = 10.0
    traj = veh.simulate(60.0, body_wrench=[F, 0, 0, 0, 0, 0], dt=0.01)
    u_inf = np.sqrt(F / abs(veh.params["X_uu"]))
    assert traj.nu[-1, 0] == pytest.approx(u_inf, rel=1e-3)
    assert np.abs(traj.nu[-1, 1:]).max() < 1e-6


@pytest.mark.parametrize("axis, coef", [(0, "X_udot"), (1, "Y_vdot"), (2, "Z_wdot")])
def test_initial_translational_acceleration(axis, coef):
    # no CG offset and no sway-yaw / heave-pitch coupling: the axes decouple exactly
    veh = auv_mj.Vehicle(params={"zg": 0.0, "Y_rdot": 0.0, "N_vdot": 0.0, "Z_qdot": 0.0, "M_wdot": 0.0})
    F, dt = 5.0, 0.002
    tau = np.zeros(6)
    tau[axis] = F
    traj = veh.simulate(2 * dt, body_wrench=tau, dt=dt)
    acc = (traj.nu[1, axis] - traj.nu[0, axis]) / dt
    assert acc == pytest.approx(F / (veh.params["m"] - veh.params[coef]), rel=1e-6)


@pytest.mark.parametrize("dB", [2.0, -3.0])
def test_heave_terminal_speed(dB):
    # Without the heave-pitch couplings (M_ww, Z_qdot) pure heave stays pure heave.
    veh = auv_mj.Vehicle(params={"B_minus_W": dB, "M_ww": 0.0, "Z_qdot": 0.0, "M_wdot": 0.0})
    traj = veh.simulate(40.0, dt=0.01)
    w_inf = -np.sign(dB) * np.sqrt(abs(dB) / abs(veh.params["Z_ww"]))   # z down: rising is w < 0
    assert traj.nu[-1, 2] == pytest.approx(w_inf, rel=1e-3)
    dz_dt = (traj.eta[-1, 2] - traj.eta[-101, 2]) / (traj.t[-1] - traj.t[-101])
    assert dz_dt == pytest.approx(w_inf, rel=1e-3)        # kinematics: NED depth rate = w


def linear_hydrostatic_periods(p):
    """Periods of M nu_dot = -G eta (roll, pitch) from the Fossen matrices."""
    M = rigid_body_matrix(p) + added_mass_matrix(p)
    G = np.zeros((6, 6))
    G[3, 3] = G[4, 4] = p["zg"] * p["m"] * p["g"]
    omega2 = np.linalg.eigvals(np.linalg.solve(M, G)).real
    omega2 = np.sort(omega2[omega2 > 1e-9])
    return 2 * np.pi / np.sqrt(omega2[::-1])   # (roll, pitch): pitch has the larger inertia


def measured_period(signal, t):
    s = signal - signal.mean()
    ups = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    tz = t[ups] - s[ups] * (t[ups + 1] - t[ups]) / (s[ups + 1] - s[ups])
    return np.diff(tz).mean()


@pytest.mark.parametrize("index, name", [(3, "roll"), (4, "pitch")])
def test_hydrostatic_periods(index, name):
    veh = auv_mj.Vehicle(effects={"damping": False, "lift": False})
    roll_T, pitch_T = linear_hydrostatic_periods(veh.params)
    expected = roll_T if name == "roll" else pitch_T
    eta0 = np.zeros(6)
    eta0[index] = 0.02                     # small angle: the linearisation holds
    traj = veh.simulate(8 * expected, eta0=eta0, dt=0.002)
    got = measured_period(traj.eta[:, index], traj.t)
    assert got == pytest.approx(expected, rel=2e-3)


def test_hand_formula_for_roll_period():
    """Roll couples to sway through the CG offset: I_eff = Ixx - K_pdot - (m zg)^2 / (m - Y_vdot)
    (exact once the sway-yaw added mass, which the hand formula ignores, is zero)."""
    p = auv_mj.Vehicle(params={"Y_rdot": 0.0, "N_vdot": 0.0}).params
    I_eff = p["Ixx"] - p["K_pdot"] - (p["m"] * p["zg"]) ** 2 / (p["m"] - p["Y_vdot"])
    T_hand = 2 * np.pi * np.sqrt(I_eff / (p["zg"] * p["m"] * p["g"]))
    assert linear_hydrostatic_periods(p)[0] == pytest.approx(T_hand, rel=1e-9)
