"""The paper's example plant, eq. (41), as a seeded Ito SDE solved by Euler-Maruyama.

    dl1 = (l2 + c l1 l2) dt + s c l1 l2 dw
    dl2 = (u + c l2 sin l1) dt + s c l2 sin l1 dw        (c = 0.1; one scalar Wiener process w)

s = `noise_scale` multiplies g (s = 0 gives the deterministic system). States are arrays of any
shape, one element per Monte-Carlo path.

Step size: dt = 1e-4 s by default (scenario key simulation.dt). The closed loop's fastest mode is
about -156 1/s (backstepping poles -33 and -156 for H = 9.9609), so dt |lambda| = 0.016 and the
Euler error is small: with noise_scale = 0, halving dt changes l1 by less than 2e-3 over the first
3 s (tests/test_paper_plant.py asserts that tolerance, and a 1e-2 match to an independent
solve_ivp reference).
"""

from __future__ import annotations

import numpy as np

DEFAULT_DT = 1e-4


class PaperPlant:
    def __init__(self, coefficient: float = 0.1, noise_scale: float = 1.0):
        self.c = float(coefficient)
        self.noise_scale = float(noise_scale)

    def drift(self, l1, l2, u):
        return l2 + self.c * l1 * l2, u + self.c * l2 * np.sin(l1)

    def diffusion(self, l1, l2):
        s = self.noise_scale * self.c
        return s * l1 * l2, s * l2 * np.sin(l1)

    def step(self, l1, l2, u, dw, dt: float):
        """One Euler-Maruyama step with Wiener increments dw (~ N(0, dt), shape of the state)."""
        # drift() and diffusion() fused: f and g share the terms c l1 l2 and c l2 sin l1
        p = self.c * l2
        q1, q2 = p * l1, p * np.sin(l1)
        h = dt + self.noise_scale * dw
        return l1 + l2 * dt + q1 * h, l2 + u * dt + q2 * h


class WienerIncrements:
    """Increments dw ~ N(0, dt) for `n_paths` paths, drawn from a seeded Generator in blocks of
    `block` steps (fewer calls; the sequence depends only on seed, n_paths, dt and block).
    Two instances made with the same arguments give bit-identical paths: that is how the three
    controllers are run on identical noise."""

    def __init__(self, rng: np.random.Generator, n_paths: int, dt: float, block: int = 2000):
        self.rng, self.n, self.sqrt_dt, self.block = rng, int(n_paths), float(np.sqrt(dt)), block
        self._buf = np.empty((0, self.n))
        self._i = 0

    def next(self) -> np.ndarray:
        if self._i == len(self._buf):
            self._buf = self.rng.standard_normal((self.block, self.n)) * self.sqrt_dt
            self._i = 0
        dw = self._buf[self._i]
        self._i += 1
        return dw
