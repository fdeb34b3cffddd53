"""Ocean current in NED (m/s): constant, first-order Gauss-Markov, or a Wiener process.

Gauss-Markov (Fossen 2021, sec. 8.3), per axis:  dV = -mu (V - V_mean) dt + sigma dW,
discretised exactly: V_k+1 = V_mean + e^(-mu dt)(V_k - V_mean) + sigma sqrt((1-e^(-2 mu dt))/(2 mu)) n_k.
Wiener: dV = sigma dW (unbounded; `limit` clips the magnitude per axis). Seeded: the same seed
gives the same current, bit for bit. The current's own acceleration (Froude-Krylov and the
added-mass force of accelerating water) is neglected: the current is taken as slowly varying.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit

KINDS = ("none", "constant", "gauss_markov", "wiener")


@njit
def _advance(v, mean, a, scale, n, limit):
    """v <- clip(mean + a (v - mean) + scale n, +-limit), in place (a = 1, mean = v: Wiener)."""
    for i in range(3):
        x = mean[i] + a * (v[i] - mean[i]) + scale[i] * n[i]
        v[i] = min(limit, max(-limit, x))


class OceanCurrent:
    """A current process. `velocity` is the present NED current; `step(dt)` advances it."""

    def __init__(self, kind: str = "constant", mean=(0.0, 0.0, 0.0), sigma=(0.0, 0.0, 0.0),
                 mu: float = 0.1, limit: float = 2.0, seed: int | None = 0,
                 rng: np.random.Generator | None = None):
        if kind not in KINDS:
            raise ValueError(f"current kind must be one of {KINDS}, got {kind!r}")
        if mu <= 0:
            raise ValueError(f"current 'mu' must be positive, got {mu}")
        self.kind = kind
        self.mean = np.asarray(mean, dtype=float).reshape(3) if kind != "none" else np.zeros(3)
        self.sigma = np.broadcast_to(np.asarray(sigma, dtype=float), (3,)).copy()
        self.mu = float(mu)
        self.limit = float(limit)
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        self.velocity = self.mean.copy()
        self._dt = None
        self._normals = []          # pre-drawn N(0, 1) triples, consumed in order (same stream)

    @classmethod
    def coerce(cls, current) -> "OceanCurrent":
        """None -> no current; a 3-sequence -> constant NED current; an OceanCurrent -> itself."""
        if current is None:
            return cls("none")
        if isinstance(current, OceanCurrent):
            return current
        return cls("constant", mean=current)

    def _coeffs(self, dt):
        if self._dt != dt:
            self._dt = dt
            a = math.exp(-self.mu * dt)
            self._a = a
            self._gm_scale = self.sigma * math.sqrt((1 - a * a) / (2 * self.mu))
            self._w_scale = self.sigma * math.sqrt(dt)
        return self._a

    def step(self, dt: float) -> np.ndarray:
        if self._dt != dt:         # a new dt, or a current that never sets _dt (no process)
            if self.kind in ("none", "constant"):
                return self.velocity
            self._coeffs(dt)
        a = self._a
        if not self._normals:       # one generator call per 1024 steps, not per step
            self._normals = list(self.rng.standard_normal((1024, 3)))[::-1]
        n = self._normals.pop()
        if self.kind == "gauss_markov":
            _advance(self.velocity, self.mean, a, self._gm_scale, n, self.limit)
        else:
            _advance(self.velocity, self.velocity, 1.0, self._w_scale, n, self.limit)
        return self.velocity
