"""High-gain observer of eq. (12) for the chain l1' = l2 + ..., l2' = u + ..., measuring y = l1 only.

    d l1^ = l2^ + H K1 (y - l1^)
    d l2^ = u   + H^2 K2 (y - l1^)

Integration scheme: exact zero-order-hold discretisation. Over one step of length dt, y and u are
held at the values passed to `step`, and the linear observer ODE is solved exactly
(x_{k+1} = Phi x_k + Gamma [y_k, u_k], from the matrix exponential). It is stable for any dt,
which matters in the vehicle loop where the control period is coarse; at the paper's dt = 1e-4 it
agrees with forward Euler to O(dt). Phi and Gamma are computed once per distinct dt.

Shapes: H, K1, K2 are scalars or arrays (e.g. one H per earth axis, shape (3,)); the state
l1_hat, l2_hat takes the broadcast shape of the initial state, the gains and y: scalar, (3,),
(N,) or (N, 3) all work, with no Python loop inside a step.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


class HighGainObserver:
    def __init__(self, H, K1=1.0, K2=1.0, l1_hat=0.0, l2_hat=0.0):
        self.H, self.K1, self.K2 = (np.asarray(v, float) for v in (H, K1, K2))
        if np.any(self.H <= 0) or np.any(self.K1 <= 0) or np.any(self.K2 <= 0):
            raise ValueError("H, K1, K2 must be positive (A = [[-K1, 1], [-K2, 0]] Hurwitz)")
        self._gain_shape = np.broadcast_shapes(self.H.shape, self.K1.shape, self.K2.shape)
        self._cache: dict[float, tuple] = {}
        self.reset(l1_hat, l2_hat)

    def reset(self, l1_hat=0.0, l2_hat=0.0) -> None:
        self.l1_hat = np.array(l1_hat, float)
        self.l2_hat = np.array(l2_hat, float)

    def error_matrix(self) -> np.ndarray:
        """H A with A = [[-K1, 1], [-K2, 0]], shape (2, 2) + gain shape: the error dynamics
        of the unscaled error (l1 - l1^, l2 - l2^) have the same eigenvalues H * eig(A)."""
        H, K1, K2 = np.broadcast_arrays(self.H, self.K1, self.K2)
        return np.array([[-H * K1, np.ones_like(H)], [-H * K2, np.zeros_like(H)]])

    def _discretise(self, dt: float) -> tuple:
        """(Phi00, Phi01, G0y, G0u, Phi10, Phi11, G1y, G1u), each of the gain shape."""
        hit = self._cache.get(dt)
        if hit is not None:
            return hit
        H, K1, K2 = np.broadcast_arrays(self.H, self.K1, self.K2)
        phi = np.empty((2, 2) + self._gain_shape)
        gam = np.empty((2, 2) + self._gain_shape)
        for idx in np.ndindex(self._gain_shape):  # once per dt, not per step
            h, k1, k2 = H[idx], K1[idx], K2[idx]
            aug = np.zeros((4, 4))
            aug[:2, :2] = [[-h * k1, 1.0], [-h * h * k2, 0.0]]
            aug[:2, 2:] = [[h * k1, 0.0], [h * h * k2, 1.0]]   # inputs (y, u)
            e = expm(aug * dt)
            phi[(slice(None), slice(None)) + idx] = e[:2, :2]
            gam[(slice(None), slice(None)) + idx] = e[:2, 2:]
        coef = (phi[0, 0], phi[0, 1], gam[0, 0], gam[0, 1], phi[1, 0], phi[1, 1], gam[1, 0], gam[1, 1])
        if self._gain_shape == ():
            coef = tuple(float(c) for c in coef)   # Python floats: cheaper per step
        self._cache[dt] = coef
        return coef

    def step(self, y, u, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance by dt with measurement y and applied control u held; return (l1^, l2^)."""
        a11, a12, b1y, b1u, a21, a22, b2y, b2u = self._discretise(float(dt))
        l1, l2 = self.l1_hat, self.l2_hat
        self.l1_hat = a11 * l1 + a12 * l2 + b1y * y + b1u * u
        self.l2_hat = a21 * l1 + a22 * l2 + b2y * y + b2u * u
        return self.l1_hat, self.l2_hat

    def scaled_error(self, l1, l2) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (13): (l1 - l1^, (l2 - l2^)/H)."""
        return l1 - self.l1_hat, (l2 - self.l2_hat) / self.H
