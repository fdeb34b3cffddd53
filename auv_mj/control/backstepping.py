"""Backstepping control law on the observer's estimates (eqs. 18, 22, 24, 26, 32, 44-46).

    z1 = l1^,  alpha1 = -H b1 z1,  z2 = l2^ - alpha1,  u = -beta H b2 z2

beta = 1 is eq. (26); beta >= 2 is the inverse-optimal law of eq. (32). Stateless: every method
works elementwise on arrays of any (broadcastable) shape; H, b1, b2 may be per-axis arrays.
"""

from __future__ import annotations

import numpy as np


class Backstepping:
    def __init__(self, H, b1, b2, beta=1.0):
        self.H, self.b1, self.b2, self.beta = (np.asarray(v, float) for v in (H, b1, b2, beta))
        if np.any((self.beta < 1.0) | ((self.beta > 1.0) & (self.beta < 2.0))):
            raise ValueError("beta must be 1 (eq. 26) or >= 2 (eq. 32)")
        # u = -(k1 l1^ + k2 l2^), the same law expanded (eq. 26's sum form): two products per step
        self._k2 = self.beta * self.H * self.b2
        self._k1 = self._k2 * self.H * self.b1

    def alpha1(self, z1):
        """Virtual control of eq. (45)."""
        return -self.H * self.b1 * z1

    def errors(self, l1_hat, l2_hat) -> tuple[np.ndarray, np.ndarray]:
        """(z1, z2) of eq. (44)."""
        z1 = np.asarray(l1_hat, float)
        return z1, l2_hat - self.alpha1(z1)

    def control(self, l1_hat, l2_hat):
        """u = -beta H b2 z2 (eqs. 26/32, 46)."""
        return -(self._k1 * l1_hat + self._k2 * l2_hat)
