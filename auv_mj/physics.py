"""The vehicle world: MuJoCo model and data with the hydrodynamic plugins applied every step.

Added mass is integrated exactly. A force proportional to this step's acceleration cannot be
fed to MuJoCo from the previous step's acceleration (that iteration has gain M_A/M_RB, above 1 in
sway and heave for REMUS, and diverges). Instead, each step solves

    (M_eff + J^T M_A J) qacc = f - J^T M_A c

for the acceleration MuJoCo's integrator will take, where M_eff is the matrix that integrator
inverts (M, plus dt times the velocity derivatives it treats implicitly), f every other
generalised force, J the map from qvel to the body velocity nu (FRD) and c = [-w x v_r; 0] the
velocity-product part of nu_r_dot. The matching wrench -M_A (J qacc + c) is then applied like any
other, so MuJoCo's own step reproduces that acceleration. Joint-limit constraint forces (fins,
gimbal at their stops) are solved by MuJoCo afterwards without M_A; the servos' command limits
sit inside the joint ranges so that this does not arise in normal use.

State at the public interface: eta = [x, y, z (NED, m), phi, theta, psi (rad, ZYX)],
nu = [u, v, w (m/s), p, q, r (rad/s)] (FRD, at the body origin = CB).
"""

from __future__ import annotations

from typing import Mapping

import mujoco
import numpy as np

from .frames import euler_to_quat, quat_flip, quat_to_euler
from .hydro import EFFECTS, AddedMass, FlowState, OceanCurrent
from .model import build_model, indices

INTEGRATORS = ("implicitfast", "euler", "rk4")
_T = np.diag([1.0, -1.0, -1.0])


class VehiclePhysics:
    """One simulated vehicle. `step()` advances by `dt` with all enabled effects applied."""

    def __init__(self, params: Mapping[str, float], effects: Mapping[str, bool] | None = None,
                 added_mass: str = "exact", dt: float = 0.002, integrator: str = "implicitfast"):
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
        if not dt > 0:
            raise ValueError(f"time step dt must be positive, got {dt!r}")
        enabled = {name: True for name in EFFECTS}
        for name, on in (effects or {}).items():
            if name not in enabled:
                raise ValueError(f"unknown hydrodynamic effect {name!r} (known: {sorted(enabled)})")
            enabled[name] = bool(on)
        self.params = params
        self.enabled = enabled
        self.dt = float(dt)
        self.integrator = integrator
        self.model = build_model(params, dt=dt, gravity=enabled["restoring"])
        m = self.model
        m.opt.integrator = (mujoco.mjtIntegrator.mjINT_EULER if integrator != "implicitfast"
                            else mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
        self.data = mujoco.MjData(m)
        self.idx = indices(m)
        self.effects = [EFFECTS[n](params) for n in ("damping", "lift", "restoring") if enabled[n]]
        self.added_mass = AddedMass(params, added_mass) if enabled["added_mass"] else None
        self.current = OceanCurrent("none")
        self.body_wrench = [0.0] * 6        # external wrench, FRD, about the CB
        self.flow = FlowState()
        nv = m.nv
        self._M = np.zeros((nv, nv))
        self._rhs = np.zeros((nv, 7))
        self._implicit = self._implicit_diagonal()
        self._nudot_r_prev = np.zeros(6)    # for the (deliberately wrong) lagged mode
        self._hydro = np.zeros(6)           # last applied hydrodynamic wrench, FRD
        self.reset()

    # --- setup ------------------------------------------------------------------------------
    def _implicit_diagonal(self) -> np.ndarray:
        """dt times the damping the integrator treats implicitly, per dof (see module doc)."""
        m = self.model
        diag = np.zeros(m.nv)
        if self.integrator == "rk4":
            return diag
        euler_damp = not (m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
        if self.integrator == "implicitfast" or euler_damp:
            diag += m.dof_damping
        if self.integrator == "implicitfast":
            for a in range(m.nu):
                if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
                    dof = m.jnt_dofadr[m.actuator_trnid[a, 0]]
                    diag[dof] += -m.actuator_biasprm[a, 2] * m.actuator_gear[a, 0] ** 2
        return self.dt * diag

    def reset(self, eta0=None, nu0=None, fins=None) -> None:
        """Place the vehicle at eta0 with body velocity nu0; fins held at `fins` (rad)."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        eta0 = np.zeros(6) if eta0 is None else np.asarray(eta0, dtype=float).reshape(6)
        nu0 = np.zeros(6) if nu0 is None else np.asarray(nu0, dtype=float).reshape(6)
        d.qpos[0:3] = eta0[0:3] * (1.0, -1.0, -1.0)
        d.qpos[3:7] = quat_flip(euler_to_quat(*eta0[3:6]))
        mujoco.mj_kinematics(m, d)
        R = d.xmat[self.idx.hull].reshape(3, 3)
        d.qvel[0:3] = R @ (_T @ nu0[0:3])
        d.qvel[3:6] = _T @ nu0[3:6]
        if fins is not None:
            self.set_fins(fins, hold=True)
        self._nudot_r_prev[:] = 0.0
        mujoco.mj_forward(m, d)

    def set_fins(self, fins, hold: bool = False) -> None:
        """Fin servo commands [upper rudder, lower rudder, port plane, starboard plane] (rad),
        clipped to the fin limit; `hold` also puts the fins there now (no servo transient)."""
        lim = self.params["fin_max"]
        fins = np.clip(np.asarray(fins, dtype=float).reshape(4), -lim, lim)
        for k in range(4):
            self.data.ctrl[self.idx.act_fins[k]] = fins[k]
            if hold:
                self.data.qpos[self.idx.fin_qpos[k]] = fins[k]

    # --- stepping ---------------------------------------------------------------------------
    def step(self) -> None:
        m, d = self.model, self.data
        vc = self.current.step(self.dt)
        if self.integrator == "rk4":
            self._rk4(vc)
            return
        mujoco.mj_step1(m, d)
        self._apply_hydro(vc)
        mujoco.mj_step2(m, d)
        if self.added_mass is not None and self.added_mass.mode == "lagged":
            self._nudot_r_prev = self._body_accel_r()

    def _body_accel_r(self) -> np.ndarray:
        """nu_r_dot = J qacc + c of the step just taken (xmat and flow are still its own)."""
        d, s = self.data, self.flow
        R = d.xmat[self.idx.hull].reshape(3, 3)
        a = d.qacc
        lin = _T @ (R.T @ a[0:3])
        return np.array([lin[0] - (s.q * s.wr - s.r * s.vr), lin[1] - (s.r * s.ur - s.p * s.wr),
                         lin[2] - (s.p * s.vr - s.q * s.ur), a[3], -a[4], -a[5]])

    def _forward(self, vc) -> None:
        """Forward dynamics with the plugins at the present state (for RK4 stages)."""
        m, d = self.model, self.data
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        self._apply_hydro(vc)
        mujoco.mj_forwardSkip(m, d, mujoco.mjtStage.mjSTAGE_VEL, 1)

    def _rk4(self, vc) -> None:
        """Classical RK4 on (qpos, qvel, act), the plugins evaluated at every stage."""
        m, d, h = self.model, self.data, self.dt
        qpos0, qvel0, act0 = d.qpos.copy(), d.qvel.copy(), d.act.copy()
        ks_v, ks_a, ks_act = [], [], []
        for c in (0.0, 0.5, 0.5, 1.0):
            if c:
                d.qpos[:] = qpos0
                mujoco.mj_integratePos(m, d.qpos, ks_v[-1], c * h)
                d.qvel[:] = qvel0 + c * h * ks_a[-1]
                d.act[:] = act0 + c * h * ks_act[-1]
            self._forward(vc)
            ks_v.append(d.qvel.copy())
            ks_a.append(d.qacc.copy())
            ks_act.append(d.act_dot.copy())
        w = (1 / 6, 1 / 3, 1 / 3, 1 / 6)
        d.qpos[:] = qpos0
        mujoco.mj_integratePos(m, d.qpos, sum(wi * k for wi, k in zip(w, ks_v)), h)
        d.qvel[:] = qvel0 + h * sum(wi * k for wi, k in zip(w, ks_a))
        d.act[:] = act0 + h * sum(wi * k for wi, k in zip(w, ks_act))
        d.time += h

    def _apply_hydro(self, vc) -> None:
        """Evaluate every effect at the present state and write the wrench into qfrc_applied."""
        d, idx, s = self.data, self.idx, self.flow
        R = d.xmat[idx.hull]                      # MuJoCo hull -> world, row-major
        vw, wb = d.qvel[0:3], d.qvel[3:6]
        # body velocity, MuJoCo FLU, then FRD (negate y, z)
        vb0 = R[0] * vw[0] + R[3] * vw[1] + R[6] * vw[2]
        vb1 = R[1] * vw[0] + R[4] * vw[1] + R[7] * vw[2]
        vb2 = R[2] * vw[0] + R[5] * vw[1] + R[8] * vw[2]
        s.u, s.v, s.w = float(vb0), float(-vb1), float(-vb2)
        s.p, s.q, s.r = float(wb[0]), float(-wb[1]), float(-wb[2])
        # body FRD -> NED rotation: T R T
        Rn = (float(R[0]), float(-R[1]), float(-R[2]), float(-R[3]), float(R[4]), float(R[5]),
              float(-R[6]), float(R[7]), float(R[8]))
        s.R = Rn
        cx, cy, cz = float(vc[0]), float(vc[1]), float(vc[2])
        s.ur = s.u - (Rn[0] * cx + Rn[3] * cy + Rn[6] * cz)
        s.vr = s.v - (Rn[1] * cx + Rn[4] * cy + Rn[7] * cz)
        s.wr = s.w - (Rn[2] * cx + Rn[5] * cy + Rn[8] * cz)
        qp = d.qpos
        s.delta_r = 0.5 * float(qp[idx.fin_qpos[0]] + qp[idx.fin_qpos[1]])
        s.delta_s = 0.5 * float(qp[idx.fin_qpos[2]] + qp[idx.fin_qpos[3]])
        s.t = float(d.time)

        out = [0.0] * 6
        for effect in self.effects:
            effect.add_wrench(s, out)
        am = self.added_mass
        if am is not None:
            am.add_wrench(s, out)
            tau_in = self._inertial(out) if am.mode == "exact" else -(am.matrix @ self._nudot_r_prev)
            for i in range(6):
                out[i] += tau_in[i]
        self._hydro[:] = out
        bw = self.body_wrench
        F = (out[0] + bw[0], -(out[1] + bw[1]), -(out[2] + bw[2]))   # FLU
        qf = d.qfrc_applied
        qf[0] = R[0] * F[0] + R[1] * F[1] + R[2] * F[2]
        qf[1] = R[3] * F[0] + R[4] * F[1] + R[5] * F[2]
        qf[2] = R[6] * F[0] + R[7] * F[1] + R[8] * F[2]
        qf[3] = out[3] + bw[3]
        qf[4] = -(out[4] + bw[4])
        qf[5] = -(out[5] + bw[5])

    def _inertial(self, wrench) -> np.ndarray:
        """The added-mass inertial wrench -M_A nu_r_dot for this step (module docstring)."""
        m, d, s = self.model, self.data, self.flow
        MA = self.added_mass.matrix
        mujoco.mj_fwdActuation(m, d)
        R = d.xmat[self.idx.hull].reshape(3, 3)
        JT = np.zeros((m.nv, 6))
        JT[0:3, 0:3] = R @ _T
        JT[3:6, 3:6] = _T
        w = np.asarray(wrench) + np.asarray(self.body_wrench)
        rhs = self._rhs
        rhs[:, 0] = d.qfrc_passive + d.qfrc_actuator - d.qfrc_bias + JT @ w
        rhs[:, 1:] = JT
        mujoco.mj_fullM(m, d, self._M)
        self._M[np.diag_indices(m.nv)] += self._implicit
        X = np.linalg.solve(self._M, rhs)
        Ja0 = JT.T @ X[:, 0]
        G = JT.T @ X[:, 1:]
        c = np.array([-(s.q * s.wr - s.r * s.vr), -(s.r * s.ur - s.p * s.wr),
                      -(s.p * s.vr - s.q * s.ur), 0.0, 0.0, 0.0])
        GM = G @ MA
        acc = np.linalg.solve(np.eye(6) + GM, Ja0 - GM @ c)   # J qacc
        nudot_r = acc + c
        self._nudot_r_prev = nudot_r
        return -(MA @ nudot_r)

    # --- state at the marine interface ------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.data.time)

    def position(self) -> np.ndarray:
        """NED position of the CB (m)."""
        return self.data.qpos[0:3] * (1.0, -1.0, -1.0)

    def quat(self) -> np.ndarray:
        """Attitude quaternion (w, x, y, z), body -> NED."""
        q = quat_flip(self.data.qpos[3:7])
        return q / np.linalg.norm(q)

    def eta(self) -> np.ndarray:
        return np.concatenate([self.position(), quat_to_euler(self.quat())])

    def nu(self) -> np.ndarray:
        """Body velocity [u, v, w, p, q, r] (FRD) at the CB."""
        d = self.data
        # the present attitude (xmat is from the start of the last step)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, d.qpos[3:7])
        R = R.reshape(3, 3)
        vb = R.T @ d.qvel[0:3]
        return np.concatenate([_T @ vb, _T @ d.qvel[3:6]])
