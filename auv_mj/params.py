"""The vehicle's parameter table (models/remus100.toml) and its validation.

`load_params(overrides, thruster, damping)` returns a read-only mapping name -> float. Every
name, unit and source lives in the TOML files; this module only reads them and refuses what is
unknown or unphysical. `damping` names a variant of the damping terms: "estimated" (the table,
Prestero's strip-theory estimates) or "sea_trial" (models/remus100_sea_trial.toml, his values
adjusted to the sea trials), applied before the overrides. Two entries are derived from the thruster kind, not tabulated: the gimbal's joint
limits `gimbal_yaw_max`, `gimbal_pitch_max` (tilt cone: both tilt_max; azimuthing: yaw
unlimited, pitch +-pi/2).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .paths import MODELS_DIR

PARAMS_FILE = MODELS_DIR / "remus100.toml"
# The damping variants: name -> the file of entries that replace the table's (None: the table).
DAMPING = {"estimated": None, "sea_trial": MODELS_DIR / "remus100_sea_trial.toml"}

# Entries that must be strictly positive, and those that must not be negative.
_POSITIVE = ("m", "L", "D", "Ixx", "Iyy", "Izz", "rho", "thrust_tau", "fin_max", "tilt_max",
             "gimbal_rate_max")
# The vectored thruster's kinds: the paper's three-rod tilt cone (default), and a fully azimuthing
# variant (gimbal yaw turns continuously, pitch +-90 deg: thrust in any direction).
THRUSTERS = ("tilt_cone", "azimuthing")
_NON_NEGATIVE = ("g",)
# The diagonal damping derivatives, quadratic and linear: drag opposes the motion (SNAME signs:
# none positive), or the hull gains energy from the water it moves through.
_DISSIPATIVE = ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr", "X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")
# Added-mass pairs that must be equal for M_A to be symmetric (potential flow guarantees it).
_SYMMETRIC_PAIRS = (("Y_rdot", "N_vdot"), ("Z_qdot", "M_wdot"))


def table(path: Path | None = None) -> dict[str, dict]:
    """The full table: name -> {value, unit, source, doc}. A malformed file raises ConfigError
    naming it and the entry (so it is not blamed on the scenario)."""
    from .schema import ConfigError, load_toml
    path = PARAMS_FILE if path is None else path
    data = load_toml(path)
    for name, entry in data.items():
        if not isinstance(entry, dict):
            raise ConfigError(path, name, f"expected a table {{ value = ..., unit = ..., source = ... }}, "
                              f"got {type(entry).__name__} {entry!r}")
        v = entry.get("value")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(path, f"{name}.value", f"expected a finite number, got {v!r}")
    return data


def defaults(path: Path | None = None) -> dict[str, float]:
    return {name: float(entry["value"]) for name, entry in table(path).items()}


def damping_variant(name: str) -> dict[str, dict]:
    """The entries (name -> {value, unit, source, doc}) the damping variant `name` puts in place
    of the table's; {} for "estimated". A variant entry the table does not have is a broken file
    (ConfigError naming it)."""
    from .schema import ConfigError
    if name not in DAMPING:
        raise ValueError(f"damping must be one of {tuple(DAMPING)}, got {name!r}")
    path = DAMPING[name]
    if path is None:
        return {}
    entries, known = table(path), table()
    for key in entries:
        if key not in known:
            raise ConfigError(path, key, "not an entry of models/remus100.toml")
    return entries


def load_params(overrides: Mapping[str, float] | None = None,
                thruster: str = "tilt_cone", damping: str = "estimated") -> Mapping[str, float]:
    """Default REMUS table, with the `damping` variant's entries and then `overrides` applied by
    name, plus the gimbal limits of the `thruster` kind; raises ValueError naming the culprit."""
    if thruster not in THRUSTERS:
        raise ValueError(f"thruster kind must be one of {THRUSTERS}, got {thruster!r}")
    params = defaults()
    params.update({k: float(e["value"]) for k, e in damping_variant(damping).items()})
    for name, value in (overrides or {}).items():
        if name not in params:
            close = [k for k in params if k.lower() == str(name).lower()]
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(f"unknown vehicle parameter {name!r}{hint}")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise ValueError(f"vehicle parameter {name!r} must be a number, got {value!r}")
        if not math.isfinite(float(value)):
            raise ValueError(f"vehicle parameter {name!r} must be finite, got {value!r}")
        params[name] = float(value)
    check(params)
    if thruster == "tilt_cone":
        params["gimbal_yaw_max"] = params["gimbal_pitch_max"] = params["tilt_max"]
    else:
        params["gimbal_yaw_max"], params["gimbal_pitch_max"] = math.inf, math.pi / 2
    return MappingProxyType(params)


def check(p: Mapping[str, float]) -> None:
    for name in _POSITIVE:
        if not p[name] > 0:
            raise ValueError(f"vehicle parameter {name!r} must be positive, got {p[name]!r}")
    for name in _NON_NEGATIVE:
        if p[name] < 0:
            raise ValueError(f"vehicle parameter {name!r} must not be negative, got {p[name]!r}")
    for name in _DISSIPATIVE:
        if p[name] > 0:
            raise ValueError(f"vehicle parameter {name!r} must not be positive (damping opposes the "
                             f"motion), got {p[name]!r}")
    for a, b in _SYMMETRIC_PAIRS:
        if p[a] != p[b]:
            raise ValueError(f"vehicle parameters {a!r} and {b!r} must be equal (M_A symmetric), "
                             f"got {p[a]!r} and {p[b]!r}")
    if p["tilt_max"] > math.pi / 2 + 1e-9:
        raise ValueError(f"vehicle parameter 'tilt_max' must lie in (0, pi/2] (0 to 90 deg), "
                         f"got {p['tilt_max']!r}")
    if p["thrust_min"] > p["thrust_max"]:
        raise ValueError(f"vehicle parameter 'thrust_min' ({p['thrust_min']}) exceeds 'thrust_max'")
    MA = added_mass_matrix(p)
    if np.linalg.eigvalsh(MA).min() < 0:
        bad = [k for k in ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot") if p[k] > 0]
        raise ValueError(f"vehicle parameter {(bad or ['Y_rdot'])[0]!r}: the added-mass matrix "
                         "M_A must be positive semi-definite (diagonal derivatives are negative)")
    eig = np.linalg.eigvalsh(rigid_body_matrix(p) + MA)
    if eig.min() <= 0:
        raise ValueError("vehicle parameters 'm', 'Ixx', 'Iyy', 'Izz', 'zg': M_RB + M_A is not "
                         f"positive definite (smallest eigenvalue {eig.min():.3g})")
    # Inertia about the CB must leave room for the CG offset (parallel-axis theorem).
    r2 = {"Ixx": p["yg"] ** 2 + p["zg"] ** 2, "Iyy": p["xg"] ** 2 + p["zg"] ** 2,
          "Izz": p["xg"] ** 2 + p["yg"] ** 2}
    for name, d2 in r2.items():
        if p[name] <= p["m"] * d2:
            raise ValueError(f"vehicle parameter {name!r} ({p[name]}) is too small for the mass "
                             f"{p['m']} kg at the CG offset: inertia about the CG would be negative")


def rigid_body_matrix(p: Mapping[str, float]) -> np.ndarray:
    """M_RB (6, 6) about the body origin (CB), FRD, with CG at (xg, yg, zg)."""
    m = p["m"]
    rg = np.array([p["xg"], p["yg"], p["zg"]])
    S = np.array([[0, -rg[2], rg[1]], [rg[2], 0, -rg[0]], [-rg[1], rg[0], 0]])
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * S
    M[3:, :3] = m * S
    M[3:, 3:] = np.diag([p["Ixx"], p["Iyy"], p["Izz"]])
    return M


def added_mass_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Fossen's M_A = -[hydrodynamic derivatives] (6, 6), positive semi-definite."""
    MA = np.zeros((6, 6))
    for i, name in enumerate(("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")):
        MA[i, i] = -p[name]
    MA[1, 5] = -p["Y_rdot"]
    MA[5, 1] = -p["N_vdot"]
    MA[2, 4] = -p["Z_qdot"]
    MA[4, 2] = -p["M_wdot"]
    return MA
