"""Hydrodynamic damping on the velocity relative to the water: quadratic cross-flow drag with
Prestero's cross terms, plus optional linear terms (zero for REMUS)."""

from __future__ import annotations

from .base import Effect, FlowState


class Damping(Effect):
    name = "damping"

    def __init__(self, params):
        super().__init__(params)
        P = params
        self._quad = (P["X_uu"], P["Y_vv"], P["Y_rr"], P["Z_ww"], P["Z_qq"], P["K_pp"],
                      P["M_ww"], P["M_qq"], P["N_vv"], P["N_rr"])
        self._lin = (P["X_u"], P["Y_v"], P["Z_w"], P["K_p"], P["M_q"], P["N_r"])

    def add_wrench(self, s: FlowState, out: list) -> None:
        Xuu, Yvv, Yrr, Zww, Zqq, Kpp, Mww, Mqq, Nvv, Nrr = self._quad
        Xu, Yv, Zw, Kp, Mq, Nr = self._lin
        ur, vr, wr, p, q, r = s.ur, s.vr, s.wr, s.p, s.q, s.r
        uu, vv, ww = ur * abs(ur), vr * abs(vr), wr * abs(wr)
        pp, qq, rr = p * abs(p), q * abs(q), r * abs(r)
        out[0] += Xuu * uu + Xu * ur
        out[1] += Yvv * vv + Yrr * rr + Yv * vr
        out[2] += Zww * ww + Zqq * qq + Zw * wr
        out[3] += Kpp * pp + Kp * p
        out[4] += Mww * ww + Mqq * qq + Mq * q
        out[5] += Nvv * vv + Nrr * rr + Nr * r
