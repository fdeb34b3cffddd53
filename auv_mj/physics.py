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

from .frames import euler_to_quat, quat_flip
from .hydro import EFFECTS, AddedMass, FlowState, OceanCurrent, fused
from .model import build_model, indices

INTEGRATORS = ("implicitfast", "euler", "rk4")
_T = np.diag([1.0, -1.0, -1.0])
# the attribute holding each of the kernel's own arrays (fused.WS_PARTS; "flow" is self.flow.a)
_WS_ATTR = {"body_wrench": "_bw", "nudot_r": "_nudot_r_prev", "hydro": "_hydro", "rhs": "_rhs",
            "implicit": "_implicit", "MA": "_MA", "MA_flu": "_MA_flu", "c_damp": "_c_damp",
            "c_lift": "_c_lift", "c_rest": "_c_rest", "c_am": "_c_am"}
_EFFECT_PART = {"damping": "c_damp", "lift": "c_lift", "restoring": "c_rest"}   # effect -> part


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
        self._bw = np.zeros(6)              # body_wrench: the kernel reads it in place
        self.flow = FlowState()
        nv = m.nv
        self._M = np.zeros((nv, nv))
        self._rhs = np.zeros(nv)
        # what the fused kernel needs: switches, coefficient vectors, M_A in FRD and FLU axes
        by_name = {e.name: e for e in self.effects}
        self._on = np.array([n in by_name for n in ("damping", "lift", "restoring")], dtype=np.bool_)
        for n, part in _EFFECT_PART.items():
            setattr(self, _WS_ATTR[part], by_name[n].c if n in by_name else np.zeros(1))
        am = self.added_mass
        self._am_mode = (fused.AM_OFF if am is None else
                         fused.AM_EXACT if am.mode == "exact" else fused.AM_LAGGED)
        self._c_am = am.c if am is not None else np.zeros(10)
        self._MA = am.matrix if am is not None else np.zeros((6, 6))
        T6 = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
        self._MA_flu = T6[:, None] * self._MA * T6[None, :]
        self._fin_adr = np.array(self.idx.fin_qpos, dtype=np.int64)
        self._implicit = self._implicit_diagonal()
        self._nudot_r_prev = np.zeros(6)    # for the (deliberately wrong) lagged mode
        self._hydro = np.zeros(6)           # last applied hydrodynamic wrench, FRD
        self._pack_kernel_data()
        self._bind_kernel_args()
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
        if self._am_mode == fused.AM_LAGGED:   # xmat and the flow state are still this step's
            fused.lagged_accel(d.xmat[self.idx.hull], d.qacc, self.flow.a, self._nudot_r_prev)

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
        """Evaluate every effect at the present state and write the wrench into qfrc_applied
        (one compiled call: auv_mj/hydro/fused.py)."""
        m, d = self.model, self.data
        if self._am_mode == fused.AM_EXACT:
            mujoco.mj_fwdActuation(m, d)
            mujoco.mj_fullM(m, d, self._M)
        if not fused.hydro_step(*self._args_pos, vc, d.time, *self._args_rest):
            raise FloatingPointError("mass matrix with added mass is not positive definite")

    def _pack_kernel_data(self) -> None:
        """Move the kernel's own arrays into one buffer (fused.pack: one argument instead of
        twelve) and rebind them, the flow state and the effects' coefficients, as its views."""
        self._ws, self._lay, views = fused.pack(
            [self.flow.a if n == "flow" else getattr(self, _WS_ATTR[n]) for n in fused.WS_PARTS])
        for name, view in zip(fused.WS_PARTS, views):
            if name == "flow":
                self.flow = FlowState(view)
            else:
                setattr(self, _WS_ATTR[name], view)
        for e in self.effects:
            e.c = getattr(self, _WS_ATTR[_EFFECT_PART[e.name]])
        if self.added_mass is not None:
            self.added_mass.c, self.added_mass.matrix = self._c_am, self._MA

    def _bind_kernel_args(self) -> None:
        """The kernel's array arguments, bound once: MuJoCo's arrays are views of fixed buffers."""
        d = self.data
        self._args_pos = (d.xmat[self.idx.hull], d.qvel, d.qpos, self._fin_adr)
        self._args_rest = (self._on, self._am_mode, self._ws, self._lay, self._M,
                           d.qfrc_passive, d.qfrc_actuator, d.qfrc_bias, d.qfrc_applied)

    @property
    def body_wrench(self) -> np.ndarray:
        """External wrench X, Y, Z, K, M, N (N, N m; FRD, about the CB), constant until changed:
        assign a 6-sequence or set items."""
        return self._bw

    @body_wrench.setter
    def body_wrench(self, w) -> None:
        self._bw[:] = np.asarray(w, dtype=float).reshape(6)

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

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(eta, nu) at the present state, in one compiled call (fused.marine_state)."""
        return self.state_speed()[0:2]

    def state_speed(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(eta, nu, u^2 + v^2 + w^2); the last is NaN if any value of eta or nu is not finite."""
        out = np.empty(12)
        speed2 = fused.marine_state(self.data.qpos, self.data.qvel, out)
        return out[0:6], out[6:12], speed2

    def eta(self) -> np.ndarray:
        """[x, y, z (NED, m), phi, theta, psi (rad, ZYX, in (-pi, pi])]."""
        return self.state()[0]

    def nu(self) -> np.ndarray:
        """Body velocity [u, v, w, p, q, r] (FRD) at the CB."""
        return self.state()[1]
