"""One compiled evaluation per physics step: flow state, every enabled effect, the exact
added-mass solve, and the generalised force on the free joint.

The effects are the kernels of their own modules (damping.py, lift.py, restoring.py,
added_mass.py), called in sequence: nothing here restates their physics. What is here is the
MuJoCo side of the bargain (see physics.py for the equations): the body velocity and attitude
from qvel/xmat, and, in "exact" mode, the Cholesky solve of

    (M_eff + B M_A' B^T) qacc = f - J^T M_A c,    B = blockdiag(R, I),  J = T6 B^T,

whose solution gives the inertial wrench -M_A (J qacc + c) that makes MuJoCo's own step take
(M_RB + M_A)^-1 tau. All frames: FRD body (MuJoCo's FLU hull axes negated in y and z).
"""

from __future__ import annotations

import numpy as np

from ..jit import njit
from .added_mass import coriolis_kernel
from .base import DELTA_R, DELTA_S, P, Q, R, R0, TIME, U, UR, V, VR, W, WR
from .damping import damping_kernel
from .lift import lift_kernel
from .restoring import restoring_kernel

# added-mass modes of the kernel
AM_OFF, AM_EXACT, AM_LAGGED = 0, 1, 2


@njit
def flow_state(xmat, qvel, qpos, fin_adr, vc, t, s):
    """Fill s from MuJoCo's hull rotation (FLU->world, row-major), qvel and fin angles."""
    Rm = xmat
    vx, vy, vz = qvel[0], qvel[1], qvel[2]
    s[U] = Rm[0] * vx + Rm[3] * vy + Rm[6] * vz
    s[V] = -(Rm[1] * vx + Rm[4] * vy + Rm[7] * vz)
    s[W] = -(Rm[2] * vx + Rm[5] * vy + Rm[8] * vz)
    s[P], s[Q], s[R] = qvel[3], -qvel[4], -qvel[5]
    # body FRD -> NED: T R T
    s[R0 + 0], s[R0 + 1], s[R0 + 2] = Rm[0], -Rm[1], -Rm[2]
    s[R0 + 3], s[R0 + 4], s[R0 + 5] = -Rm[3], Rm[4], Rm[5]
    s[R0 + 6], s[R0 + 7], s[R0 + 8] = -Rm[6], Rm[7], Rm[8]
    cx, cy, cz = vc[0], vc[1], vc[2]
    s[UR] = s[U] - (s[R0 + 0] * cx + s[R0 + 3] * cy + s[R0 + 6] * cz)
    s[VR] = s[V] - (s[R0 + 1] * cx + s[R0 + 4] * cy + s[R0 + 7] * cz)
    s[WR] = s[W] - (s[R0 + 2] * cx + s[R0 + 5] * cy + s[R0 + 8] * cz)
    s[DELTA_R] = 0.5 * (qpos[fin_adr[0]] + qpos[fin_adr[1]])
    s[DELTA_S] = 0.5 * (qpos[fin_adr[2]] + qpos[fin_adr[3]])
    s[TIME] = t


@njit
def _cholesky_solve(A, b, n):
    """Solve A x = b in place (x in b) for symmetric positive definite A (lower factor in A)."""
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if d <= 0.0:
            return False
        d = np.sqrt(d)
        A[j, j] = d
        for i in range(j + 1, n):
            x = A[i, j]
            for k in range(j):
                x -= A[i, k] * A[j, k]
            A[i, j] = x / d
    for i in range(n):                     # L y = b
        x = b[i]
        for k in range(i):
            x -= A[i, k] * b[k]
        b[i] = x / A[i, i]
    for i in range(n - 1, -1, -1):         # L^T x = y
        x = b[i]
        for k in range(i + 1, n):
            x -= A[k, i] * b[k]
        b[i] = x / A[i, i]
    return True


# the kernel's own arrays, in one buffer (see pack): their order there
WS_PARTS = ("body_wrench", "nudot_r", "hydro", "flow", "rhs", "implicit", "MA", "MA_flu",
            "c_damp", "c_lift", "c_rest", "c_am")


def pack(arrays):
    """(ws, lay, views): the arrays copied into one float buffer ws, lay[i]:lay[i+1] the i-th's
    slice, views the same arrays as views of ws (shapes kept). Each array argument of a numba
    call costs ~60 ns to unbox, and hydro_step is called every physics step."""
    sizes = [a.size for a in arrays]
    lay = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    ws = np.concatenate([np.asarray(a, float).ravel() for a in arrays])
    views = [ws[lay[i]:lay[i + 1]].reshape(np.shape(a)) for i, a in enumerate(arrays)]
    return ws, lay, views


@njit
def hydro_step(xmat, qvel, qpos, fin_adr, vc, t, on, am_mode, ws, lay, A, qfrc_passive,
               qfrc_actuator, qfrc_bias, qfrc_applied):
    """Write the step's generalised force into qfrc_applied[0:6]; ws[lay] holds WS_PARTS:
    hydro receives the hydrodynamic wrench (FRD, about the CB, body wrench excluded); nudot_r
    the relative body acceleration used (exact) or to be used next step (lagged, updated by the
    caller). on = (damping, lift, restoring); A holds M (mj_fullM) and is overwritten."""
    body_wrench, nudot_r, hydro = ws[lay[0]:lay[1]], ws[lay[1]:lay[2]], ws[lay[2]:lay[3]]
    s, rhs, implicit = ws[lay[3]:lay[4]], ws[lay[4]:lay[5]], ws[lay[5]:lay[6]]
    MA, MA_flu = ws[lay[6]:lay[7]].reshape((6, 6)), ws[lay[7]:lay[8]].reshape((6, 6))
    c_damp, c_lift, c_rest, c_am = (ws[lay[8]:lay[9]], ws[lay[9]:lay[10]], ws[lay[10]:lay[11]],
                                    ws[lay[11]:lay[12]])
    flow_state(xmat, qvel, qpos, fin_adr, vc, t, s)
    out = hydro
    for i in range(6):
        out[i] = 0.0
    if on[0]:
        damping_kernel(c_damp, s, out)
    if on[1]:
        lift_kernel(c_lift, s, out)
    if on[2]:
        restoring_kernel(c_rest, s, out)
    if am_mode != AM_OFF:
        coriolis_kernel(c_am, s, out)
    tau = np.empty(6)
    for i in range(6):
        tau[i] = out[i] + body_wrench[i]
    Rm = xmat
    if am_mode == AM_EXACT:
        nv = A.shape[0]
        for i in range(nv):
            A[i, i] += implicit[i]
        # + B M_A' B^T on the free joint's 6 dofs (B = blockdiag(R, I))
        BM = np.zeros((6, 6))
        for i in range(3):
            for j in range(6):
                BM[i, j] = Rm[3 * i] * MA_flu[0, j] + Rm[3 * i + 1] * MA_flu[1, j] + Rm[3 * i + 2] * MA_flu[2, j]
        for i in range(3, 6):
            for j in range(6):
                BM[i, j] = MA_flu[i, j]
        for i in range(6):
            for j in range(3):
                A[i, j] += BM[i, 0] * Rm[3 * j] + BM[i, 1] * Rm[3 * j + 1] + BM[i, 2] * Rm[3 * j + 2]
            for j in range(3, 6):
                A[i, j] += BM[i, j]
        # c = [-w x v_r; 0] and the right-hand side f - J^T M_A c
        p, q, r, ur, vr, wr = s[P], s[Q], s[R], s[UR], s[VR], s[WR]
        c0, c1, c2 = r * vr - q * wr, p * wr - r * ur, q * ur - p * vr
        w = np.empty(6)
        for i in range(6):
            w[i] = tau[i] - (MA[i, 0] * c0 + MA[i, 1] * c1 + MA[i, 2] * c2)
        w[1], w[2], w[4], w[5] = -w[1], -w[2], -w[4], -w[5]          # FRD -> FLU
        for i in range(nv):
            rhs[i] = qfrc_passive[i] + qfrc_actuator[i] - qfrc_bias[i]
        for i in range(3):
            rhs[i] += Rm[3 * i] * w[0] + Rm[3 * i + 1] * w[1] + Rm[3 * i + 2] * w[2]
        for i in range(3, 6):
            rhs[i] += w[i]
        if not _cholesky_solve(A, rhs, nv):
            return False
        # nu_r_dot = T6 B^T qacc + c
        l0 = Rm[0] * rhs[0] + Rm[3] * rhs[1] + Rm[6] * rhs[2]
        l1 = Rm[1] * rhs[0] + Rm[4] * rhs[1] + Rm[7] * rhs[2]
        l2 = Rm[2] * rhs[0] + Rm[5] * rhs[1] + Rm[8] * rhs[2]
        nudot_r[0], nudot_r[1], nudot_r[2] = l0 + c0, -l1 + c1, -l2 + c2
        nudot_r[3], nudot_r[4], nudot_r[5] = rhs[3], -rhs[4], -rhs[5]
    if am_mode != AM_OFF:                    # exact: this step's; lagged: the last step's
        for i in range(6):
            x = 0.0
            for j in range(6):
                x -= MA[i, j] * nudot_r[j]
            out[i] += x
            tau[i] += x
    # wrench at the body origin -> free-joint generalised force (world force, body torque)
    F0, F1, F2 = tau[0], -tau[1], -tau[2]
    qfrc_applied[0] = Rm[0] * F0 + Rm[1] * F1 + Rm[2] * F2
    qfrc_applied[1] = Rm[3] * F0 + Rm[4] * F1 + Rm[5] * F2
    qfrc_applied[2] = Rm[6] * F0 + Rm[7] * F1 + Rm[8] * F2
    qfrc_applied[3], qfrc_applied[4], qfrc_applied[5] = tau[3], -tau[4], -tau[5]
    return True


@njit
def lagged_accel(xmat, qacc, s, nudot_r):
    """nu_r_dot = J qacc + c of the step just taken (the lagged mode's next input)."""
    Rm = xmat
    p, q, r, ur, vr, wr = s[P], s[Q], s[R], s[UR], s[VR], s[WR]
    l0 = Rm[0] * qacc[0] + Rm[3] * qacc[1] + Rm[6] * qacc[2]
    l1 = Rm[1] * qacc[0] + Rm[4] * qacc[1] + Rm[7] * qacc[2]
    l2 = Rm[2] * qacc[0] + Rm[5] * qacc[1] + Rm[8] * qacc[2]
    nudot_r[0] = l0 + (r * vr - q * wr)
    nudot_r[1] = -l1 + (p * wr - r * ur)
    nudot_r[2] = -l2 + (q * ur - p * vr)
    nudot_r[3], nudot_r[4], nudot_r[5] = qacc[3], -qacc[4], -qacc[5]


@njit
def marine_state(qpos, qvel, out):
    """out[0:6] = eta (x, y, z NED; phi, theta, psi ZYX in (-pi, pi]); out[6:12] = nu (FRD),
    from the free joint's qpos/qvel (the present attitude, not the step-start xmat). Returns
    u^2 + v^2 + w^2, or NaN if any of the 12 values is not finite (the divergence check in one
    comparison)."""
    w, x, y, z = qpos[3], qpos[4], -qpos[5], -qpos[6]          # body -> NED quaternion
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    out[0], out[1], out[2] = qpos[0], -qpos[1], -qpos[2]
    phi = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    st = 2 * (w * y - z * x)
    theta = np.arcsin(min(1.0, max(-1.0, st)))
    psi = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    out[3] = np.pi if phi == -np.pi else phi
    out[4] = theta
    out[5] = np.pi if psi == -np.pi else psi
    # body velocity: R_ned^T v_ned with v_ned = T v_world (R_ned from the NED quaternion)
    vx, vy, vz = qvel[0], -qvel[1], -qvel[2]
    r00 = 1 - 2 * (y * y + z * z); r01 = 2 * (x * y - w * z); r02 = 2 * (x * z + w * y)
    r10 = 2 * (x * y + w * z); r11 = 1 - 2 * (x * x + z * z); r12 = 2 * (y * z - w * x)
    r20 = 2 * (x * z - w * y); r21 = 2 * (y * z + w * x); r22 = 1 - 2 * (x * x + y * y)
    out[6] = r00 * vx + r10 * vy + r20 * vz
    out[7] = r01 * vx + r11 * vy + r21 * vz
    out[8] = r02 * vx + r12 * vy + r22 * vz
    out[9], out[10], out[11] = qvel[3], -qvel[4], -qvel[5]
    total = 0.0
    for i in range(12):
        total += out[i]
    if total - total != 0.0:           # inf or nan somewhere
        return np.nan
    return out[6] * out[6] + out[7] * out[7] + out[8] * out[8]
