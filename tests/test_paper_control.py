"""The reusable control objects: high-gain observer, backstepping law, probability gain, PID."""

import numpy as np
import pytest
from scipy.linalg import expm

from auv_mj.control import (PID, Backstepping, ConstantP, HighGainObserver, PiecewiseLinearP,
                            ProbabilityGain, RandomUniformP)


def run_observer_on_double_integrator(H, K1, K2, dt=1e-4, T=1.0):
    """Noise-free linear plant l1' = l2, l2' = u (exact per step for held u); returns t, error."""
    obs = HighGainObserver(H, K1, K2, 0.0, 0.0)
    l1, l2 = 1.0, -2.0
    n = round(T / dt)
    err = np.empty((n + 1, 2))
    for i in range(n + 1):
        err[i] = l1 - obs.l1_hat, l2 - obs.l2_hat
        u = np.sin(3.0 * i * dt)
        obs.step(l1, u, dt)
        l1, l2 = l1 + l2 * dt + 0.5 * u * dt * dt, l2 + u * dt
    return np.arange(n + 1) * dt, err


@pytest.mark.parametrize("H", [2.0, 10.0])
def test_observer_error_follows_the_eigenvalues_of_HA(H):
    K1, K2 = 3.0, 2.0                     # eig(A) = -1, -2: eig(HA) = -H, -2H
    t, err = run_observer_on_double_integrator(H, K1, K2, T=6.0 / H)
    M = np.array([[-H * K1, 1.0], [-H * H * K2, 0.0]])   # unscaled error matrix, eig = H eig(A)
    lam = np.linalg.eigvals(M)
    assert np.allclose(np.sort(lam.real), np.sort(H * np.linalg.eigvals([[-K1, 1], [-K2, 0]]).real))
    every = slice(None, None, 50)
    predicted = np.array([expm(M * s) @ err[0] for s in t[every]])
    # y is held over each step (zero-order hold): the deviation from the continuous error is O(H dt)
    assert np.abs(err[every] - predicted).max() < 5 * H * 1e-4 * np.abs(err[0]).max()
    # each modal coordinate (left eigenvectors of M) decays at its own eigenvalue
    lam, W = np.linalg.eig(M.T)
    for k in range(2):
        q = np.abs(err @ W[:, k].real)
        window = (t > 0.5 / H) & (t < 3.0 / H)
        rate = np.polyfit(t[window], np.log(q[window]), 1)[0]
        assert rate == pytest.approx(lam[k].real, rel=0.01)


def test_observer_complex_eigenvalues_decay_at_their_real_part():
    H = 9.9609                             # the paper: K1 = K2 = 1, eig(HA) = H (-1/2 +- i sqrt(3)/2)
    t, err = run_observer_on_double_integrator(H, 1.0, 1.0, T=2.0)
    norm = np.linalg.norm(err, axis=1)
    envelope = [norm[(t >= a) & (t < a + 0.2)].max() for a in (0.4, 1.4)]
    rate = np.log(envelope[1] / envelope[0]) / 1.0
    assert rate == pytest.approx(-H / 2, rel=0.1)


def test_observer_shapes_and_per_axis_gains_match_scalar_observers():
    H = np.array([2.0, 5.0, 9.0])
    rng = np.random.default_rng(0)
    y, u = rng.normal(size=(50, 4, 3)), rng.normal(size=(50, 4, 3))
    vec = HighGainObserver(H, 1.0, 1.0, np.zeros((4, 3)), np.zeros((4, 3)))
    single = [HighGainObserver(h, 1.0, 1.0) for h in H]
    for k in range(50):
        vec.step(y[k], u[k], 0.01)
        for a, obs in enumerate(single):
            obs.step(y[k][:, a], u[k][:, a], 0.01)
    for a, obs in enumerate(single):
        assert np.allclose(vec.l1_hat[:, a], obs.l1_hat, rtol=1e-12, atol=1e-12)
        assert np.allclose(vec.l2_hat[:, a], obs.l2_hat, rtol=1e-12, atol=1e-12)


def test_observer_scaled_error_is_eq_13():
    obs = HighGainObserver(4.0, 1.0, 1.0, 1.0, 2.0)
    e1, e2 = obs.scaled_error(3.0, 10.0)
    assert (e1, e2) == (2.0, 2.0)


def test_observer_is_stable_at_coarse_steps():
    # exact discretisation stays bounded at H dt = 5, where forward Euler of eq. (12) explodes
    H, dt = 50.0, 0.1
    t, err = run_observer_on_double_integrator(H, 1.0, 1.0, dt=dt, T=20.0)
    assert np.all(np.isfinite(err)) and np.abs(err).max() < 5.0
    x = np.zeros(2)
    for _ in range(50):
        x = x + dt * np.array([x[1] + H * (1.0 - x[0]), H * H * (1.0 - x[0])])
    assert np.abs(x).max() > 1e6


def test_backstepping_law_by_hand():
    law = Backstepping(H=2.0, b1=3.0, b2=5.0)
    l1h, l2h = np.array([1.0, -0.5]), np.array([0.5, 2.0])
    z1, z2 = law.errors(l1h, l2h)
    assert np.array_equal(z1, l1h)
    assert np.allclose(law.alpha1(z1), -2.0 * 3.0 * l1h)
    assert np.allclose(z2, l2h + 2.0 * 3.0 * l1h)
    assert np.allclose(law.control(l1h, l2h), -2.0 * 5.0 * z2)
    assert np.allclose(Backstepping(2.0, 3.0, 5.0, beta=2.0).control(l1h, l2h), -20.0 * z2)
    with pytest.raises(ValueError):
        Backstepping(2.0, 3.0, 5.0, beta=1.5)


def test_bernoulli_statistics_and_hold():
    gate = ProbabilityGain(0.0, 1.0, ConstantP(0.3), period=0.01, rng=np.random.default_rng(4))
    n_paths, n_periods, per = 500, 200, 10          # 10 steps of 1 ms per period
    xi = np.empty((n_periods * per, n_paths))
    for i in range(n_periods * per):
        gate.step(i * 1e-3, np.ones(n_paths))
        xi[i] = gate.xi
    blocks = xi.reshape(n_periods, per, n_paths)
    assert np.all(blocks == blocks[:, :1, :])        # held for the whole period
    draws = blocks[:, 0, :]
    p_hat = draws.mean()
    assert abs(p_hat - 0.3) < 4 * np.sqrt(0.3 * 0.7 / draws.size)
    # independent from period to period and between paths
    lag = np.corrcoef(draws[:-1].ravel(), draws[1:].ravel())[0, 1]
    assert abs(lag) < 4 / np.sqrt(draws.size)
    assert set(np.unique(draws)) == {0.0, 1.0}


def test_gate_output_is_exactly_zero_when_off_and_expected_gain():
    gate = ProbabilityGain(0.0, 1.0, ConstantP(0.5), 1e-3, np.random.default_rng(1))
    u_bs = np.linspace(-3, 3, 1000) + 0.1
    u = gate.step(0.0, u_bs)
    assert np.all(u[gate.xi == 0] == 0.0) and np.all(u[gate.xi == 1] == u_bs[gate.xi == 1])
    gate2 = ProbabilityGain(0.2, 0.8, ConstantP(0.5), 1e-3, np.random.default_rng(1))
    u2 = gate2.step(0.0, u_bs)
    assert np.allclose(u2, np.where(gate2.xi == 1, 1.0, 0.2) * u_bs)
    assert gate2.expected_gain == pytest.approx(0.6)


def test_gate_seeded_reproducibility_and_shared_actuator_shape():
    def draws(seed):
        g = ProbabilityGain(0.0, 1.0, RandomUniformP(0.2, 0.9), 0.01, np.random.default_rng(seed),
                            xi_shape=(6, 1))
        out = []
        for k in range(30):
            g.step(k * 0.01, np.ones((6, 3)))
            out.append((g.xi.copy(), g.P.copy()))
        return out
    a, b, c = draws(7), draws(7), draws(8)
    assert all(np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1]) for x, y in zip(a, b))
    assert not all(np.array_equal(x[1], y[1]) for x, y in zip(a, c))
    assert a[0][0].shape == (6, 1)


def test_probability_schedules():
    rng = np.random.default_rng(0)
    P = RandomUniformP(0.4, 0.7)(0.0, (100000,), rng)
    assert P.min() >= 0.4 and P.max() <= 0.7 and abs(P.mean() - 0.55) < 0.002
    table = PiecewiseLinearP([0.0, 2.0, 4.0], [1.0, 0.5, 0.5])
    assert table(1.0, (), rng) == pytest.approx(0.75) and table(9.0, (), rng) == pytest.approx(0.5)
    assert table.mean(4.0) == pytest.approx((0.75 * 2 + 0.5 * 2) / 4, abs=1e-3)
    with pytest.raises(ValueError):
        ConstantP(1.2)
    with pytest.raises(ValueError):
        PiecewiseLinearP([0.0, 0.0], [0.5, 0.5])


def test_pid_anti_windup_clamps_the_integral_while_saturated():
    pid = PID(kp=10.0, ki=5.0, kd=0.0, u_max=1.0)
    for _ in range(1000):
        u = pid.step(2.0, 0.01)          # large constant error: saturated all the time
    assert u == -1.0
    assert pid.integral == 0.0           # frozen: e drives u further into the limit
    free = PID(kp=10.0, ki=5.0, kd=0.0)  # no limit: the integral grows
    for _ in range(1000):
        free.step(2.0, 0.01)
    assert free.integral == pytest.approx(-2.0 * 10.0)


def test_pid_regulates_a_double_integrator_and_has_no_derivative_kick():
    pid = PID(kp=3.0, ki=1.0, kd=3.0, u_max=4.0, derivative_tau=0.05)
    y, v, dt = np.array([5.0, -2.0]), np.zeros(2), 1e-3
    first = pid.step(y, dt)
    assert np.allclose(first, np.clip(-3.0 * y, -4, 4))   # derivative starts at 0
    for _ in range(30000):
        u = pid.step(y, dt)
        assert np.all(np.abs(u) <= 4.0)
        y, v = y + v * dt, v + u * dt
    assert np.abs(y).max() < 1e-2
