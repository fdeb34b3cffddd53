"""Independent reference implementation of the 6-DOF Fossen equations for the REMUS-100.

This module is deliberately self-contained: pure numpy + scipy, it reads the parameter table
``models/remus100.toml`` itself and does not import anything from ``auv_mj``. The tests in
``tests/test_fossen_reference.py`` compare the MuJoCo vehicle against it, so the two must stay
independent implementations of the same equations.

Equations of motion (Fossen 2011/2021 notation), body frame FRD with origin at the centre of
buoyancy (CB), NED earth frame, SI units::

    M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r
        = tau + d(nu_r) + l(nu_r, delta) - g(eta)

* ``nu = [u, v, w, p, q, r]`` body velocity, ``nu_r = nu - [R^T v_c; 0]`` relative to the water.
  For a constant NED current, ``d/dt (R^T v_c) = -omega x (R^T v_c)`` so
  ``nu_r_dot = nu_dot + [omega x v_c_body; 0]``.
* ``d`` is the damping force (quadratic cross-flow drag + optional linear terms) and ``l`` the
  lift and fin force, both written as forces on the right-hand side (drag coefficients < 0).
* The lift coefficients in the table are Prestero's COMBINED coefficients; the Munk (added-mass)
  part of each is produced by ``C_A`` so only the remainder is applied here (see
  ``lift_remainders``; ``tests/test_fossen_reference.py`` checks that C_A + remainders reproduce
  the combined coefficients).
* ``g(eta)``: weight ``W = m g`` at ``r_g``, buoyancy ``B = W + B_minus_W`` at the origin.

State integrated: ``[x, y, z, qw, qx, qy, qz, u, v, w, p, q, r]`` (quaternion body->NED).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from scipy.integrate import solve_ivp

PARAM_FILE = Path(__file__).resolve().parents[2] / "models" / "remus100.toml"

#: Switchable effects (all on by default). ``added_mass`` removes M_A entirely (and with it
#: C_A and the current's M_A term); ``coriolis_a`` removes only the C_A(nu_r) nu_r term.
EFFECTS = ("coriolis_rb", "added_mass", "coriolis_a", "damping", "lift", "fins", "restoring")


# ----------------------------------------------------------------------------- parameters

def load_params(params: Mapping[str, float] | None = None, damping: str = "estimated") -> dict[str, float]:
    """Read the parameter table, then the damping variant's file models/remus100_<damping>.toml
    unless "estimated", and apply overrides (unknown names raise KeyError)."""
    with open(PARAM_FILE, "rb") as fh:
        table = tomllib.load(fh)
    values = {name: float(entry["value"]) for name, entry in table.items()}
    if damping != "estimated":
        with open(PARAM_FILE.with_name(f"remus100_{damping}.toml"), "rb") as fh:
            for name, entry in tomllib.load(fh).items():
                if name not in values:
                    raise KeyError(f"unknown parameter {name!r} in the {damping} variant")
                values[name] = float(entry["value"])
    for name, value in (params or {}).items():
        if name not in values:
            raise KeyError(f"unknown parameter {name!r}")
        values[name] = float(value)
    return values


# ----------------------------------------------------------------------------- small math

def skew(a: Sequence[float]) -> np.ndarray:
    """S(a) with S(a) b = a x b."""
    ax, ay, az = a
    return np.array([[0.0, -az, ay], [az, 0.0, -ax], [-ay, ax, 0.0]])


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a (x) b, quaternions as [w, x, y, z]."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """Rotation matrix R (body -> NED) of a unit quaternion [w, x, y, z]."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def euler_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    """ZYX Euler angles -> quaternion [w, x, y, z] body -> NED (R = Rz(psi) Ry(theta) Rx(phi))."""
    qx = np.array([np.cos(phi / 2), np.sin(phi / 2), 0.0, 0.0])
    qy = np.array([np.cos(theta / 2), 0.0, np.sin(theta / 2), 0.0])
    qz = np.array([np.cos(psi / 2), 0.0, 0.0, np.sin(psi / 2)])
    return quat_mul(qz, quat_mul(qy, qx))


def quat_to_euler(q: np.ndarray) -> np.ndarray:
    """Quaternion(s) [..., 4] -> ZYX Euler angles [..., 3] (phi, theta, psi) in (-pi, pi]."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    phi = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    theta = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    psi = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return wrap_angle(np.stack([phi, theta, psi], axis=-1))


def wrap_angle(a):
    """Wrap angle(s) to (-pi, pi]."""
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


# ----------------------------------------------------------------------------- model terms

def rigid_body_mass(p: Mapping[str, float]) -> np.ndarray:
    """M_RB about the origin (CB): [[m I, -m S(r_g)], [m S(r_g), I_o]]."""
    m = p["m"]
    Sg = skew([p["xg"], p["yg"], p["zg"]])
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * Sg
    M[3:, :3] = m * Sg
    M[3:, 3:] = np.diag([p["Ixx"], p["Iyy"], p["Izz"]])
    return M


def added_mass(p: Mapping[str, float]) -> np.ndarray:
    """M_A = -[added-mass derivatives] (positive definite for the REMUS table)."""
    return -np.array([
        [p["X_udot"], 0, 0, 0, 0, 0],
        [0, p["Y_vdot"], 0, 0, 0, p["Y_rdot"]],
        [0, 0, p["Z_wdot"], 0, p["Z_qdot"], 0],
        [0, 0, 0, p["K_pdot"], 0, 0],
        [0, 0, p["M_wdot"], 0, p["M_qdot"], 0],
        [0, p["N_vdot"], 0, 0, 0, p["N_rdot"]],
    ], dtype=float)


def coriolis_rb(p: Mapping[str, float], nu: np.ndarray) -> np.ndarray:
    """Fossen's C_RB(nu) about a point that is not the CG (skew-symmetric form)."""
    m = p["m"]
    rg = np.array([p["xg"], p["yg"], p["zg"]])
    Io = np.diag([p["Ixx"], p["Iyy"], p["Izz"]])
    v1, v2 = nu[:3], nu[3:]
    off = -m * skew(v1) - m * skew(skew(v2) @ rg)
    C = np.zeros((6, 6))
    C[:3, 3:] = off
    C[3:, :3] = off
    C[3:, 3:] = m * skew(skew(v1) @ rg) - skew(Io @ v2)
    return C


def coriolis_rb_newton_euler(p: Mapping[str, float], nu: np.ndarray) -> np.ndarray:
    """C_RB(nu) nu from Newton-Euler (used only to cross-check ``coriolis_rb``)."""
    m = p["m"]
    rg = np.array([p["xg"], p["yg"], p["zg"]])
    Io = np.diag([p["Ixx"], p["Iyy"], p["Izz"]])
    v, w = nu[:3], nu[3:]
    force = m * (np.cross(w, v) + np.cross(w, np.cross(w, rg)))
    moment = np.cross(w, Io @ w) + m * np.cross(rg, np.cross(w, v))
    return np.concatenate([force, moment])


def coriolis_added(MA: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
    """C_A(nu_r) = [[0, -S(a)], [-S(a), -S(b)]] with [a; b] = M_A nu_r."""
    ab = MA @ nu_r
    Sa, Sb = skew(ab[:3]), skew(ab[3:])
    C = np.zeros((6, 6))
    C[:3, 3:] = -Sa
    C[3:, :3] = -Sa
    C[3:, 3:] = -Sb
    return C


def damping_force(p: Mapping[str, float], nu_r: np.ndarray) -> np.ndarray:
    """Quadratic cross-flow drag + linear damping, as a force on the right-hand side."""
    u, v, w, pp, q, r = nu_r
    return np.array([
        p["X_uu"] * u * abs(u) + p["X_u"] * u,
        p["Y_vv"] * v * abs(v) + p["Y_rr"] * r * abs(r) + p["Y_v"] * v,
        p["Z_ww"] * w * abs(w) + p["Z_qq"] * q * abs(q) + p["Z_w"] * w,
        p["K_pp"] * pp * abs(pp) + p["K_p"] * pp,
        p["M_ww"] * w * abs(w) + p["M_qq"] * q * abs(q) + p["M_q"] * q,
        p["N_vv"] * v * abs(v) + p["N_rr"] * r * abs(r) + p["N_r"] * r,
    ])


def lift_remainders(p: Mapping[str, float]) -> dict[str, float]:
    """Combined lift coefficients minus the Munk parts that C_A(nu_r) nu_r already produces.

    Derivation: with [a; b] = M_A nu, the force -C_A(nu) nu = [a x w; a x v + b x w], where
    a = -[X_udot u, Y_vdot v + Y_rdot r, Z_wdot w + Z_qdot q], b = -[K_pdot p, M_wdot w + M_qdot q,
    N_vdot v + N_rdot r]. Collecting the terms linear in u:
        Y: X_udot u r          Z: -X_udot u q
        M: (X_udot - Z_wdot) u w - Z_qdot u q
        N: (Y_vdot - X_udot) u v + Y_rdot u r
    (no u v term in Y, no u w term in Z; b x w contributes no u terms).
    """
    return {
        "Y_uv": p["Y_uv"],
        "Z_uw": p["Z_uw"],
        "Y_ur": p["Y_ur"] - p["X_udot"],
        "Z_uq": p["Z_uq"] + p["X_udot"],
        "M_uw": p["M_uw"] - (p["X_udot"] - p["Z_wdot"]),
        "M_uq": p["M_uq"] + p["Z_qdot"],
        "N_uv": p["N_uv"] - (p["Y_vdot"] - p["X_udot"]),
        "N_ur": p["N_ur"] - p["Y_rdot"],
    }


def lift_force(rem: Mapping[str, float], nu_r: np.ndarray) -> np.ndarray:
    """Hull + fin lift remainders (force on the right-hand side)."""
    u, v, w, _, q, r = nu_r
    return np.array([
        0.0,
        rem["Y_uv"] * u * v + rem["Y_ur"] * u * r,
        rem["Z_uw"] * u * w + rem["Z_uq"] * u * q,
        0.0,
        rem["M_uw"] * u * w + rem["M_uq"] * u * q,
        rem["N_uv"] * u * v + rem["N_ur"] * u * r,
    ])


def fin_angles(p: Mapping[str, float], fins: Sequence[float]) -> tuple[float, float]:
    """[upper rudder, lower rudder, port plane, stbd plane] -> (delta_r, delta_s).

    Each fin is clipped to +-fin_max, then the pair is averaged (the mean of two clipped fins is
    itself within +-fin_max).
    """
    f = np.clip(np.asarray(fins, dtype=float), -p["fin_max"], p["fin_max"])
    return 0.5 * (f[0] + f[1]), 0.5 * (f[2] + f[3])


def fin_force(p: Mapping[str, float], nu_r: np.ndarray, delta_r: float, delta_s: float) -> np.ndarray:
    """Fin control force (right-hand side), proportional to u_r^2."""
    uu = nu_r[0] ** 2
    return np.array([
        0.0,
        p["Y_uudr"] * uu * delta_r,
        p["Z_uuds"] * uu * delta_s,
        0.0,
        p["M_uuds"] * uu * delta_s,
        p["N_uudr"] * uu * delta_r,
    ])


def restoring_force(p: Mapping[str, float], R: np.ndarray) -> np.ndarray:
    """-g(eta): weight W at r_g pointing down in NED, buoyancy B at the origin pointing up."""
    W = p["m"] * p["g"]
    B = W + p["B_minus_W"]
    f_g = R.T @ np.array([0.0, 0.0, W])
    f_b = R.T @ np.array([0.0, 0.0, -B])
    rg = np.array([p["xg"], p["yg"], p["zg"]])
    return np.concatenate([f_g + f_b, np.cross(rg, f_g)])


# ----------------------------------------------------------------------------- model

class FossenModel:
    """Right-hand side of the REMUS-100 equations of motion."""

    def __init__(self, params: Mapping[str, float] | None = None,
                 effects: Mapping[str, bool] | None = None):
        self.p = load_params(params)
        self.effects = {name: True for name in EFFECTS}
        for name, on in (effects or {}).items():
            if name not in self.effects:
                raise KeyError(f"unknown effect {name!r}; known: {EFFECTS}")
            self.effects[name] = bool(on)
        self.M_RB = rigid_body_mass(self.p)
        self.M_A = added_mass(self.p) if self.effects["added_mass"] else np.zeros((6, 6))
        self.M = self.M_RB + self.M_A
        self.M_inv = np.linalg.inv(self.M)
        self.lift_rem = lift_remainders(self.p)

    def hydro_force(self, nu_r: np.ndarray, delta_r: float = 0.0, delta_s: float = 0.0) -> np.ndarray:
        """All hydrodynamic forces that depend on nu_r: -C_A nu_r + damping + lift + fins."""
        f = np.zeros(6)
        if self.effects["coriolis_a"]:
            f -= coriolis_added(self.M_A, nu_r) @ nu_r
        if self.effects["damping"]:
            f += damping_force(self.p, nu_r)
        if self.effects["lift"]:
            f += lift_force(self.lift_rem, nu_r)
        if self.effects["fins"]:
            f += fin_force(self.p, nu_r, delta_r, delta_s)
        return f

    def accel(self, nu: np.ndarray, R: np.ndarray, tau: np.ndarray, delta_r: float = 0.0,
              delta_s: float = 0.0, current_ned: np.ndarray | None = None) -> np.ndarray:
        """nu_dot for body velocity nu, attitude R (body -> NED) and body wrench tau."""
        omega = nu[3:]
        vc_body = np.zeros(3) if current_ned is None else R.T @ current_ned
        nu_r = nu - np.concatenate([vc_body, np.zeros(3)])
        f = np.array(tau, dtype=float) + self.hydro_force(nu_r, delta_r, delta_s)
        if self.effects["coriolis_rb"]:
            f -= coriolis_rb(self.p, nu) @ nu
        if self.effects["restoring"]:
            f += restoring_force(self.p, R)
        # M_A nu_r_dot = M_A nu_dot + M_A [omega x v_c_body; 0]
        f -= self.M_A @ np.concatenate([np.cross(omega, vc_body), np.zeros(3)])
        return self.M_inv @ f

    def state_derivative(self, x: np.ndarray, tau: np.ndarray, delta_r: float, delta_s: float,
                         current_ned: np.ndarray | None) -> np.ndarray:
        q = x[3:7] / np.linalg.norm(x[3:7])
        nu = x[7:13]
        R = quat_to_rot(q)
        pos_dot = R @ nu[:3]
        q_dot = 0.5 * quat_mul(q, np.concatenate([[0.0], nu[3:]]))
        nu_dot = self.accel(nu, R, tau, delta_r, delta_s, current_ned)
        return np.concatenate([pos_dot, q_dot, nu_dot])

    def kinetic_energy(self, nu: np.ndarray) -> np.ndarray:
        """1/2 nu^T (M_RB + M_A) nu for nu of shape (6,) or (N, 6)."""
        nu = np.atleast_2d(nu)
        return 0.5 * np.einsum("ni,ij,nj->n", nu, self.M, nu)


@dataclass
class ReferenceTrajectory:
    t: np.ndarray      # (N,)
    eta: np.ndarray    # (N, 6) x, y, z, phi, theta, psi (ZYX, wrapped to (-pi, pi])
    quat: np.ndarray   # (N, 4) w, x, y, z body -> NED, unit norm
    nu: np.ndarray     # (N, 6) u, v, w, p, q, r body FRD
    model: FossenModel


def simulate_reference(T: float, body_wrench: Sequence[float], eta0: Sequence[float],
                       nu0: Sequence[float], fins: Sequence[float] = (0, 0, 0, 0),
                       current: Sequence[float] | None = None,
                       params: Mapping[str, float] | None = None,
                       t_eval: Sequence[float] | None = None,
                       effects: Mapping[str, bool] | None = None,
                       method: str = "DOP853", rtol: float = 1e-10,
                       atol: float = 1e-12) -> ReferenceTrajectory:
    """Integrate the reference model from (eta0, nu0) for T seconds.

    ``body_wrench`` [X, Y, Z, K, M, N] is a constant body-frame wrench about the origin (CB);
    ``fins`` = [upper rudder, lower rudder, port plane, stbd plane] (rad, constant);
    ``current`` a constant NED water velocity [vx, vy, vz] or None.
    ``t_eval`` defaults to 0.01 s samples over [0, T].
    """
    model = FossenModel(params, effects)
    tau = np.asarray(body_wrench, dtype=float).reshape(6)
    delta_r, delta_s = fin_angles(model.p, fins)
    vc = None if current is None else np.asarray(current, dtype=float).reshape(3)
    eta0 = np.asarray(eta0, dtype=float).reshape(6)
    x0 = np.concatenate([eta0[:3], euler_to_quat(*eta0[3:]), np.asarray(nu0, dtype=float).reshape(6)])

    if t_eval is None:
        n = int(round(T / 0.01))
        t_eval = np.linspace(0.0, T, n + 1)
    t_eval = np.asarray(t_eval, dtype=float)
    t_end = max(float(T), float(t_eval[-1]))

    sol = solve_ivp(lambda t, x: model.state_derivative(x, tau, delta_r, delta_s, vc),
                    (0.0, t_end), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    X = sol.y.T
    quat = X[:, 3:7] / np.linalg.norm(X[:, 3:7], axis=1, keepdims=True)
    quat = quat * np.where(quat[:, :1] < 0, -1.0, 1.0)  # canonical sign: w >= 0
    eta = np.concatenate([X[:, :3], quat_to_euler(quat)], axis=1)
    return ReferenceTrajectory(t=sol.t, eta=eta, quat=quat, nu=X[:, 7:13], model=model)
