"""Hull and fin lift: Prestero's combined coefficients minus their added-mass parts, plus the fin
control forces.

Prestero's combined Y_ur, M_uw, ... include the Munk moment and the other added-mass terms that
C_A(nu_r) already produces (added_mass.py). Applying both would count them twice, so only the
remainder is applied here:

    Y_uv' = Y_uv                       Z_uw' = Z_uw
    Y_ur' = Y_ur - X_udot              Z_uq' = Z_uq + X_udot
    M_uw' = M_uw + (Z_wdot - X_udot)   N_uv' = N_uv - (Y_vdot - X_udot)
    M_uq' = M_uq + Z_qdot              N_ur' = N_ur - Y_rdot

(REMUS: 6.15, -6.15, -10.57, 10.57, -3.93, -3.93). Fin terms are per pair, on the mean deflection:
delta_r = (upper + lower) / 2, delta_s = (port + starboard) / 2. A differential deflection (upper
against lower, port against starboard) cancels in the mean and has no effect: Prestero's model
has no roll-control term, and neither has this one.
"""

from __future__ import annotations

from typing import Mapping

from .base import Effect, FlowState


def remainders(P: Mapping[str, float]) -> dict[str, float]:
    """Lift coefficients with the added-mass parts removed (see module docstring)."""
    return {
        "Y_uv": P["Y_uv"],
        "Y_ur": P["Y_ur"] - P["X_udot"],
        "Z_uw": P["Z_uw"],
        "Z_uq": P["Z_uq"] + P["X_udot"],
        "M_uw": P["M_uw"] + (P["Z_wdot"] - P["X_udot"]),
        "M_uq": P["M_uq"] + P["Z_qdot"],
        "N_uv": P["N_uv"] - (P["Y_vdot"] - P["X_udot"]),
        "N_ur": P["N_ur"] - P["Y_rdot"],
    }


class Lift(Effect):
    name = "lift"

    def __init__(self, params):
        super().__init__(params)
        c = remainders(params)
        self._c = (c["Y_uv"], c["Y_ur"], c["Z_uw"], c["Z_uq"], c["M_uw"], c["M_uq"],
                   c["N_uv"], c["N_ur"], params["Y_uudr"], params["Z_uuds"], params["M_uuds"],
                   params["N_uudr"])

    def add_wrench(self, s: FlowState, out: list) -> None:
        Yuv, Yur, Zuw, Zuq, Muw, Muq, Nuv, Nur, Ydr, Zds, Mds, Ndr = self._c
        ur, vr, wr, q, r = s.ur, s.vr, s.wr, s.q, s.r
        uu = ur * ur
        dr, ds = s.delta_r, s.delta_s
        out[1] += Yuv * ur * vr + Yur * ur * r + Ydr * uu * dr
        out[2] += Zuw * ur * wr + Zuq * ur * q + Zds * uu * ds
        out[4] += Muw * ur * wr + Muq * ur * q + Mds * uu * ds
        out[5] += Nuv * ur * vr + Nur * ur * r + Ndr * uu * dr
