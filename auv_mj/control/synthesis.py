"""Gain synthesis of the paper (eqs. 16-17, 22, 25, 34-37, 45-47): P, b1, b2, c1(H) and H1*.

Every number here is computed from (Cf, Cg, K1, K2); nothing is typed in. Two readings of the
bound H1* are reported, as ../shared/paper/NOTES.md asks:

* ``H_star``: the correct P (solution of A^T P + P A = -I), with ||P|| its spectral norm, which
  for a symmetric positive definite P equals lambda_max(P) (1.809 for K1 = K2 = 1): 15.591.
* ``H_star_paper_P``: the paper's printed P = [[0, -1/2], [-1/2, 1]] with the paper's own numbers,
  ||P|| = sqrt(6)/2 (that matrix's Frobenius norm) and lambda_max = (1 + sqrt 2)/2: 9.403.
  (The spectral norm of that matrix would give 9.286, the Frobenius norm of the correct P 16.967:
  only the combinations above reproduce NOTES.md.)

Neither is the paper's stated H1* = 9.9609, which is kept as the simulation's H.
Eq. (37) multiplied by H^2 is the cubic of eqs. (35)-(36), so its fixed point is the same root.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

# The paper's printed P (Section 4), kept only to reproduce its bound; it solves no Lyapunov equation.
PAPER_P = np.array([[0.0, -0.5], [-0.5, 1.0]])


def observer_matrix(K1: float, K2: float) -> np.ndarray:
    """A of eq. (12): the scaled observer error obeys d l~ = H A l~ dt + ... (eq. 14)."""
    return np.array([[-K1, 1.0], [-K2, 0.0]])


def lyapunov_P(K1: float, K2: float) -> np.ndarray:
    """P solving A^T P + P A = -I (A Hurwitz for K1, K2 > 0)."""
    A = observer_matrix(K1, K2)
    if np.any(np.linalg.eigvals(A).real >= 0):
        raise ValueError(f"A is not Hurwitz for K1={K1}, K2={K2}")
    P = solve_continuous_lyapunov(A.T, -np.eye(2))
    return 0.5 * (P + P.T)


def b1_coefficient(l1_sq: float = 1.0) -> float:
    """Eq. (22) b1 = 1/2 + l1^2/4 + 2, with l1^2 replaced by a constant (eq. 45 uses 1)."""
    return 0.5 + l1_sq / 4.0 + 2.0


def d_coefficients(b1: float) -> tuple[float, float, float]:
    """Eq. (25) for i = 2 with b0 = 0 and unit state weights, as eq. (45)-(46) evaluate it:
    d20 = 1 + b1, d21 = b1 b0 - b1^2 + 1 (the paper's 1 - b1^2), d22 = b1."""
    return 1.0 + b1, 1.0 - b1 ** 2, b1


def b2_coefficient(d20: float, d21: float, d22: float) -> float:
    """Eq. (46): b2 = d20^2/4 + d21^2/4 + d22 + 2."""
    return d20 ** 2 / 4.0 + d21 ** 2 / 4.0 + d22 + 2.0


def c1(H, Cf: float, Cg: float, lambda_max_P: float):
    """Eq. (17)/(47): c1(H) = 3 (Cf^2 + lambda_max(P) Cg^2) (1 + 1/H)^2."""
    return 3.0 * (Cf ** 2 + lambda_max_P * Cg ** 2) * (1.0 + 1.0 / np.asarray(H, float)) ** 2


def h_star(Cf: float, Cg: float, b1: float, lambda_max_P: float, norm_P: float) -> float:
    """H1* of eqs. (35)-(37): the largest real root of H^3 - (D + 3||P||^2) H^2 - 2 D H - D,
    D = 24 (Cf^2 + lambda_max(P) Cg^2) b1^2; 0 if no root is positive (case ii)."""
    D = 24.0 * (Cf ** 2 + lambda_max_P * Cg ** 2) * b1 ** 2
    roots = np.roots([1.0, -(D + 3.0 * norm_P ** 2), -2.0 * D, -D])
    real = roots[np.abs(roots.imag) < 1e-9 * max(1.0, np.abs(roots).max())].real
    return float(max(0.0, real.max())) if real.size else 0.0


@dataclass(frozen=True)
class Gains:
    """The synthesised gains; `to_json` gives the keys of gains.json."""

    P: list
    lambda_max_P: float
    norm_P: float
    b1: float
    d20: float
    d21: float
    d22: float
    b2: float
    c1: float
    H_star: float
    H_star_paper_P: float
    H: float

    def to_json(self) -> dict:
        return asdict(self)


def synthesise(Cf: float, Cg: float, K1: float, K2: float, H: float, l1_sq: float = 1.0) -> Gains:
    """All of Section 3's design numbers for the chain with growth constants Cf, Cg."""
    P = lyapunov_P(K1, K2)
    lam = float(np.linalg.eigvalsh(P).max())
    norm = float(np.linalg.norm(P, 2))
    b1 = b1_coefficient(l1_sq)
    d20, d21, d22 = d_coefficients(b1)
    b2 = b2_coefficient(d20, d21, d22)
    lam_paper = float(np.linalg.eigvalsh(PAPER_P).max())       # (1 + sqrt 2)/2
    norm_paper = float(np.linalg.norm(PAPER_P, "fro"))         # sqrt(6)/2
    return Gains(
        P=P.tolist(), lambda_max_P=lam, norm_P=norm, b1=b1, d20=d20, d21=d21, d22=d22, b2=b2,
        c1=float(c1(H, Cf, Cg, lam)),
        H_star=h_star(Cf, Cg, b1, lam, norm),
        H_star_paper_P=h_star(Cf, Cg, b1, lam_paper, norm_paper),
        H=float(H),
    )
