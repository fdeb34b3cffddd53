"""The one interface every hydrodynamic effect implements.

Each physics step the vehicle builds one `FlowState` (body velocities in FRD, relative to the
water where it matters) and asks each enabled effect to add its body-frame wrench
[X, Y, Z, K, M, N] (N, N m; FRD, about the CB) into a shared 6-list. Plain floats on purpose:
a step evaluates a few hundred products, and tiny numpy calls would cost more than the physics.
"""

from __future__ import annotations

from typing import Mapping


class FlowState:
    """What an effect may look at, for one step. Angles in rad, velocities in m/s and rad/s.

    u, v, w, p, q, r  absolute body velocity (FRD)
    ur, vr, wr        body linear velocity relative to the water (the current is irrotational,
                      so the relative angular velocity is p, q, r)
    R                 body -> NED rotation, row-major 9-tuple
    delta_r, delta_s  mean rudder and mean stern-plane deflection
    t                 simulation time (s)
    """

    __slots__ = ("u", "v", "w", "p", "q", "r", "ur", "vr", "wr", "R", "delta_r", "delta_s", "t")

    def __init__(self):
        for name in self.__slots__:
            setattr(self, name, 0.0)
        self.R = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


class Effect:
    """Base class: a named, parameterised contributor of a body wrench."""

    name = "effect"

    def __init__(self, params: Mapping[str, float]):
        self.params = params

    def add_wrench(self, s: FlowState, out: list) -> None:  # pragma: no cover - interface
        raise NotImplementedError
