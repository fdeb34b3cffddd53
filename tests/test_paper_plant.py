"""The paper's plant (eq. 41): Euler-Maruyama step, step-size convergence, independent reference."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_mj.paper.plant import PaperPlant, WienerIncrements
from auv_mj.paper.reproduce import simulate
from auv_mj.paper.scenario import load_scenario, validate_scenario


def scenario(**sim):
    sc = load_scenario()
    sc["simulation"].update(sim)
    return sc


def test_euler_maruyama_step_by_hand():
    plant = PaperPlant(0.1, noise_scale=0.5)
    l1, l2, u, dw, dt = 2.0, -3.0, 4.0, 0.02, 1e-3
    n1, n2 = plant.step(l1, l2, u, dw, dt)
    f1, f2 = l2 + 0.1 * l1 * l2, u + 0.1 * l2 * np.sin(l1)
    g1, g2 = 0.5 * 0.1 * l1 * l2, 0.5 * 0.1 * l2 * np.sin(l1)
    assert n1 == pytest.approx(l1 + f1 * dt + g1 * dw, rel=1e-14)
    assert n2 == pytest.approx(l2 + f2 * dt + g2 * dw, rel=1e-14)
    assert plant.drift(l1, l2, u) == (f1, f2)
    assert plant.diffusion(l1, l2) == pytest.approx((g1, g2))


def test_wiener_increments_are_seeded_and_have_variance_dt():
    a = WienerIncrements(np.random.default_rng(3), 400, 1e-3, block=100)
    b = WienerIncrements(np.random.default_rng(3), 400, 1e-3, block=100)
    xa = np.array([a.next() for _ in range(250)])
    xb = np.array([b.next() for _ in range(250)])
    assert np.array_equal(xa, xb)
    assert xa.var() == pytest.approx(1e-3, rel=0.02) and abs(xa.mean()) < 4 * np.sqrt(1e-3 / xa.size)


def reference_backstepping(sc, t_eval):
    """Eqs. (41)-(44) with g = 0 and u = -H b2 (l2^ + H b1 l1^), written out independently."""
    H, b1 = 9.9609, 0.5 + 1 / 4 + 2
    d20, d21, d22 = 1 + b1, 1 - b1 ** 2, b1
    b2 = d20 ** 2 / 4 + d21 ** 2 / 4 + d22 + 2

    def rhs(t, x):
        l1, l2, l1h, l2h = x
        u = -H * b2 * (l2h + H * b1 * l1h)
        return [l2 + 0.1 * l1 * l2, u + 0.1 * l2 * np.sin(l1), l2h + H * (l1 - l1h), u + H ** 2 * (l1 - l1h)]

    sol = solve_ivp(rhs, (0, t_eval[-1]), [5, 0, 0, 0], method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=t_eval)
    return sol.y


def test_deterministic_backstepping_matches_an_independent_integration():
    sc = scenario(duration=3.0)
    sc["plant"]["noise_scale"] = 0.0
    tr = simulate("backstepping", sc, seed=1, runs=1).trajectory
    ref = reference_backstepping(sc, tr["t"])
    assert np.abs(tr["l1"] - ref[0]).max() < 1e-2
    assert np.abs(tr["l1_hat"] - ref[2]).max() < 1e-2


def test_halving_dt_changes_the_deterministic_trajectory_by_less_than_5e_3():
    runs = {}
    for dt in (1e-4, 5e-5):
        sc = scenario(duration=3.0, dt=dt)
        sc["plant"]["noise_scale"] = 0.0
        runs[dt] = simulate("backstepping", sc, seed=1, runs=1).trajectory   # both recorded every 1 ms
    assert np.array_equal(runs[1e-4]["t"], runs[5e-5]["t"])
    assert np.abs(runs[1e-4]["l1"] - runs[5e-5]["l1"]).max() < 5e-3


def test_noise_scale_multiplies_g():
    sc = scenario(duration=0.5)
    quiet = simulate("backstepping", sc | {"plant": sc["plant"] | {"noise_scale": 0.0}}, 1, 1)
    noisy = simulate("backstepping", sc, 1, 1)
    assert not np.array_equal(quiet.trajectory["l1"], noisy.trajectory["l1"])


def test_scenario_rejects_a_period_that_is_not_a_multiple_of_dt():
    from auv_mj.schema import ConfigError
    with pytest.raises(ConfigError, match="probability_gain.period"):
        validate_scenario({"probability_gain": {"period": 0.00015}}, "x.toml")
