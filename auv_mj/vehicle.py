"""`Vehicle`: the public entry point to the simulated REMUS-class AUV.

    veh = auv_mj.Vehicle(params={"B_minus_W": 2.0})
    traj = veh.simulate(60.0, body_wrench=[10, 2, -1, 0, 0.3, 0.5], dt=0.002)

Frames: NED earth, FRD body, origin at the CB; see auv_mj/frames.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .errors import Diverged
from .hydro import OceanCurrent
from .params import load_params
from .physics import VehiclePhysics


@dataclass(frozen=True)
class Trajectory:
    """Sampled motion. t (N,) s; eta (N, 6) [x, y, z (NED, m), phi, theta, psi (rad, ZYX,
    wrapped to (-pi, pi])]; quat (N, 4) (w, x, y, z) body -> NED; nu (N, 6) [u, v, w, p, q, r]
    (FRD, at the CB)."""

    t: np.ndarray
    eta: np.ndarray
    quat: np.ndarray
    nu: np.ndarray


class Vehicle:
    """A REMUS-100-class vehicle: the parameter table plus the choice of effects.

    params:     overrides of models/remus100.toml by name (unknown or unphysical: ValueError)
    effects:    name -> bool for any registered effect (auv_mj.hydro.effects()): the plugin's
                added_mass, damping, lift, restoring (on by default) and those added with
                auv_mj.hydro.register_effect (off by default)
    added_mass: "exact" (default) or "lagged" (previous-step acceleration; diverges for REMUS,
                kept to demonstrate why auv_mj does not do it)
    thruster:   "tilt_cone" (default: the propeller axis tilts at most tilt_max, any azimuth) or
                "azimuthing" (gimbal yaw continuous, pitch +-90 deg)
    damping:    "estimated" (default: Prestero's strip-theory damping, the table) or
                "sea_trial" (his values adjusted to the sea trials, models/remus100_sea_trial.toml;
                `params` apply on top)
    """

    def __init__(self, params: Mapping[str, float] | None = None,
                 effects: Mapping[str, bool] | None = None, added_mass: str = "exact",
                 thruster: str = "tilt_cone", damping: str = "estimated"):
        self.thruster = thruster
        self.damping = damping
        self.params = load_params(params, thruster, damping)
        self.effects = dict(effects or {})
        self.added_mass = added_mass
        self.physics(dt=0.002)        # validate the combination now, not on first use

    def physics(self, dt: float = 0.002, integrator: str = "implicitfast") -> VehiclePhysics:
        """A fresh simulated instance of this vehicle."""
        return VehiclePhysics(self.params, self.effects, self.added_mass, dt, integrator)

    def simulate(self, duration: float, body_wrench=None, eta0=None, nu0=None, dt: float = 0.002,
                 fins=None, current=None, integrator: str = "implicitfast",
                 max_speed: float = 50.0) -> Trajectory:
        """Open-loop motion under a constant body wrench [X, Y, Z, K, M, N] (N, N m; FRD, about
        the CB), thruster off, fins held at `fins` (rad). `current`: None, a constant NED
        velocity (m/s) or an OceanCurrent. Samples every step, t = 0 included."""
        if not duration > 0:
            raise ValueError(f"duration must be positive, got {duration!r}")
        phys = self.physics(dt, integrator)
        phys.current = OceanCurrent.coerce(current)
        phys.body_wrench = [float(x) for x in np.asarray(
            np.zeros(6) if body_wrench is None else body_wrench, dtype=float).reshape(6)]
        phys.reset(eta0, nu0, fins=np.zeros(4) if fins is None else fins)
        n = int(round(duration / dt))
        from .frames import quat_flip, quat_to_euler
        from .physics import marine_state
        d, step = phys.data, phys.step
        qpos, state, t = np.empty((n + 1, d.qpos.size)), np.empty((n + 1, 12)), np.empty(n + 1)
        limit2 = max_speed * max_speed
        for k in range(n + 1):          # the raw state and nu per step; the rest in one pass below
            if k:
                step()
            qpos[k], t[k] = d.qpos, d.time
            row = state[k]
            speed2 = marine_state(qpos[k], d.qvel, row)    # NaN if any value is not finite
            # (the largest body component is below max_speed whenever |v| is)
            if not speed2 < limit2 and (math.isnan(speed2) or not max(abs(row[6]), abs(row[7]), abs(row[8])) < max_speed):
                raise Diverged(f"simulation diverged at t = {t[k]:.3f} s (nu = {row[6:12]})")
        nu = state[:, 6:12]
        eta = np.empty((n + 1, 6))
        eta[:, 0:3] = qpos[:, 0:3] * (1.0, -1.0, -1.0)
        quat = quat_flip(qpos[:, 3:7])
        quat /= np.linalg.norm(quat, axis=1)[:, None]
        eta[:, 3:6] = quat_to_euler(quat)
        return Trajectory(t, eta, quat, nu)
