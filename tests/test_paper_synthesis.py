"""Gain synthesis: the Lyapunov solution and the numbers of NOTES.md's hand check."""

import numpy as np
import pytest

from auv_mj.control.synthesis import (PAPER_P, c1, h_star, lyapunov_P, observer_matrix,
                                      synthesise)


@pytest.mark.parametrize("K1,K2", [(1.0, 1.0), (2.0, 3.0), (0.7, 5.0)])
def test_P_solves_the_lyapunov_equation(K1, K2):
    A = observer_matrix(K1, K2)
    P = lyapunov_P(K1, K2)
    assert np.allclose(A.T @ P + P @ A, -np.eye(2), atol=1e-12)
    assert np.allclose(P, P.T) and np.all(np.linalg.eigvalsh(P) > 0)


def test_non_hurwitz_A_is_rejected():
    with pytest.raises(ValueError):
        lyapunov_P(-1.0, 1.0)


def test_synthesis_matches_the_hand_check_of_NOTES():
    g = synthesise(Cf=0.1, Cg=0.1, K1=1.0, K2=1.0, H=9.9609)
    assert np.round(g.P, 3).tolist() == [[1.0, -0.5], [-0.5, 1.5]]
    assert round(g.lambda_max_P, 3) == 1.809 and round(g.norm_P, 3) == 1.809
    assert (g.b1, g.d20, g.d22) == (2.75, 3.75, 2.75) and g.d21 == pytest.approx(-6.5625)
    assert round(g.b2, 3) == 19.032
    assert round(g.H_star, 3) == 15.591
    assert round(g.H_star_paper_P, 3) == 9.403
    assert g.H == 9.9609


def test_paper_P_numbers_are_its_frobenius_norm_and_lambda_max():
    assert np.linalg.norm(PAPER_P, "fro") == pytest.approx(np.sqrt(6) / 2)
    assert np.linalg.eigvalsh(PAPER_P).max() == pytest.approx((1 + np.sqrt(2)) / 2)
    # the paper's P solves no Lyapunov equation for these gains
    A = observer_matrix(1.0, 1.0)
    assert not np.allclose(A.T @ PAPER_P + PAPER_P @ A, -np.eye(2))


def test_H_star_is_the_root_of_the_cubic_and_the_fixed_point_of_eq_37():
    g = synthesise(0.1, 0.1, 1.0, 1.0, 9.9609)
    D = 24 * (0.1 ** 2 + g.lambda_max_P * 0.1 ** 2) * g.b1 ** 2
    H = g.H_star
    assert H ** 3 - (D + 3 * g.norm_P ** 2) * H ** 2 - 2 * D * H - D == pytest.approx(0, abs=1e-8)
    # eq. (37): H = 8 c1(H) b1^2 + 3 ||P||^2
    assert 8 * c1(H, 0.1, 0.1, g.lambda_max_P) * g.b1 ** 2 + 3 * g.norm_P ** 2 == pytest.approx(H)
    # the bound grows with the growth constants and is 0 when there is nothing to dominate
    assert h_star(0.2, 0.2, g.b1, g.lambda_max_P, g.norm_P) > H
    assert h_star(0.0, 0.0, g.b1, g.lambda_max_P, 0.0) == 0.0


def test_c1_of_eq_17_equals_eq_47_for_the_example():
    lam = (1 + np.sqrt(2)) / 2
    for H in (2.0, 9.9609, 30.0):
        assert c1(H, 0.1, 0.1, lam) == pytest.approx(3 / 100 * (1 + lam) * (1 + 1 / H) ** 2)
