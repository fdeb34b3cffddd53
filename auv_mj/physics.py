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
from scipy.linalg.lapack import dposv as _dposv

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
        self._diag = np.diag_indices(nv)
        if self.added_mass is not None:     # M_A in MuJoCo's FLU hull axes: T6 M_A T6
            self._T6 = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
            self._MA_flu = self._T6[:, None] * self.added_mass.matrix * self._T6[None, :]
            self._B = np.eye(6)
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
        # plain floats: this runs every step, and numpy scalar access costs more than the math
        R = d.xmat[idx.hull].tolist()             # MuJoCo hull -> world, row-major
        vx, vy, vz, wx, wy, wz = d.qvel[0:6].tolist()
        # body velocity, MuJoCo FLU (R^T v), then FRD (negate y, z)
        s.u = R[0] * vx + R[3] * vy + R[6] * vz
        s.v = -(R[1] * vx + R[4] * vy + R[7] * vz)
        s.w = -(R[2] * vx + R[5] * vy + R[8] * vz)
        s.p, s.q, s.r = wx, -wy, -wz
        # body FRD -> NED rotation: T R T
        Rn = (R[0], -R[1], -R[2], -R[3], R[4], R[5], -R[6], R[7], R[8])
        s.R = Rn
        cx, cy, cz = vc.tolist()
        s.ur = s.u - (Rn[0] * cx + Rn[3] * cy + Rn[6] * cz)
        s.vr = s.v - (Rn[1] * cx + Rn[4] * cy + Rn[7] * cz)
        s.wr = s.w - (Rn[2] * cx + Rn[5] * cy + Rn[8] * cz)
        qp = d.qpos
        f = idx.fin_qpos
        s.delta_r = 0.5 * (qp[f[0]] + qp[f[1]]).item()
        s.delta_s = 0.5 * (qp[f[2]] + qp[f[3]]).item()
        s.t = d.time

        bw = self.body_wrench
        out = list(bw)
        for effect in self.effects:
            effect.add_wrench(s, out)
        am = self.added_mass
        if am is not None:
            am.add_wrench(s, out)
            tau_in = self._inertial(out) if am.mode == "exact" else -(am.matrix @ self._nudot_r_prev)
            out = [a + b for a, b in zip(out, tau_in.tolist())]
        self._hydro[:] = out
        self._hydro -= bw
        F0, F1, F2 = out[0], -out[1], -out[2]        # FLU
        qf = d.qfrc_applied
        qf[0:6] = (R[0] * F0 + R[1] * F1 + R[2] * F2,
                   R[3] * F0 + R[4] * F1 + R[5] * F2,
                   R[6] * F0 + R[7] * F1 + R[8] * F2,
                   out[3], -out[4], -out[5])

    def _inertial(self, wrench) -> np.ndarray:
        """The added-mass inertial wrench -M_A nu_r_dot for this step (module docstring).

        Solves (M_eff + J^T M_A J) qacc = f - J^T M_A c by Cholesky. With B = blockdiag(R, I)
        and M_A' = T6 M_A T6 (M_A in MuJoCo's FLU hull axes), J = T6 B^T on the free joint's
        dofs, so J^T M_A J = B M_A' B^T: two 6x6 products a step."""
        m, d, s = self.model, self.data, self.flow
        mujoco.mj_fwdActuation(m, d)
        B = self._B
        B[0:3, 0:3] = self.data.xmat[self.idx.hull].reshape(3, 3)
        A = self._M
        mujoco.mj_fullM(m, d, A)
        A[self._diag] += self._implicit
        A[0:6, 0:6] += B @ self._MA_flu @ B.T
        # c = [-w x v_r; 0] (FRD); -J^T M_A c and the other wrenches as generalised forces
        p, q, r, ur, vr, wr = s.p, s.q, s.r, s.ur, s.vr, s.wr
        c = np.array((r * vr - q * wr, p * wr - r * ur, q * ur - p * vr, 0.0, 0.0, 0.0))
        rhs = d.qfrc_passive + d.qfrc_actuator - d.qfrc_bias
        rhs[0:6] += B @ (self._T6 * (np.array(wrench) - self.added_mass.matrix @ c))
        _, qacc, info = _dposv(A, rhs, lower=0, overwrite_a=1, overwrite_b=1)
        if info != 0:
            raise FloatingPointError(f"mass matrix with added mass not positive definite (dposv info {info})")
        nudot_r = self._T6 * (B.T @ qacc[0:6]) + c
        self._nudot_r_prev = nudot_r
        return -(self.added_mass.matrix @ nudot_r)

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
