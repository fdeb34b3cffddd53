"""Vehicle scenario files (TOML): the schema, loading with full validation, and overrides.

Every key is declared here (or, for [controller] and [controller.design], by the fields of
`AutopilotConfig` and `DesignChoices`, so the controller and its file format cannot drift
apart). Unknown keys, wrong types and out-of-range values raise `ConfigError(file, key, reason)`.
scenarios/README.md documents every key; `auv-mj list` lists the shipped files.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from .control.autopilot import AutopilotConfig
from .control.design import DesignChoices
from .hydro.current import KINDS as CURRENT_KINDS
from .params import DAMPING, THRUSTERS, defaults, load_params
from .paths import SCENARIOS_DIR
from .schema import ConfigError, Field, Section, apply_overrides, load_toml, validate

CONTROLLER_KINDS = ("probability_gain", "backstepping", "pid", "none")
SUITES = ("ideal", "realistic")
ESTIMATORS = ("observer", "filter", "filter_observer")


def _from_dataclass(cls, extra: dict | None = None) -> Section:
    """A schema section from a config dataclass: each field's default gives its kind."""
    fields = {}
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(f.default_factory() if f.default_factory is not dataclasses.MISSING else None):
            continue                   # nested dataclasses are their own sections
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        md = f.metadata
        kind = md.get("kind") or {bool: "bool", int: "int", float: "float", str: "str",
                                  list: "floats"}[type(default)]
        fields[f.name] = Field(kind, default, doc=md.get("doc", ""), unit=md.get("unit", ""),
                               min=md.get("min"), max=md.get("max"), choices=md.get("choices"),
                               length=md.get("length"))
    fields.update(extra or {})
    return Section(fields)


def _sensor(rate, noise, n, doc, unit) -> Section:
    return Section({
        "rate": Field("float", rate, f"{doc}: sample rate", "Hz", min=1e-3),
        "noise": Field("float", noise, "white-noise standard deviation", unit, min=0.0),
        "bias": Field("floats", [0.0] * n, "constant bias per component", unit, length=n),
        "dropout": Field("float", 0.0, "probability that a sample is lost (the last one is kept)", "", min=0.0, max=1.0),
    })


def _rate(default, doc) -> Field:
    return Field("float", default, f"{doc}: sample rate", "Hz", min=1e-3)


# the realistic suite (instruments.py); defaults and their instrument classes: scenarios/README.md
REALISTIC = {
    "usbl": Section({
        "rate": _rate(1.0, "USBL fix (x, y, z of the CB at the ping)"),
        "latency": Field("float", 1.0, "time from the ping to the fix's arrival; the fix is where the vehicle was at the ping", "s", min=0.0),
        "noise_a": Field("float", 0.1, "noise sd a + b * slant range, per NED axis: constant part a", "m", min=0.0),
        "noise_b": Field("float", 0.005, "noise sd a + b * slant range: part b per metre of slant range to the transponder", "1", min=0.0),
        "outlier_probability": Field("float", 0.02, "probability that a fix is an outlier (multipath)", "1", min=0.0, max=1.0),
        "outlier_sigma": Field("float", 5.0, "sd of an outlier's extra error per axis", "m", min=0.0),
        "dropout": Field("float", 0.05, "probability that a fix is lost", "1", min=0.0, max=1.0),
        "transponder": Field("floats", [0.0, 0.0, 0.0], "position of the USBL head (the ship's transducer), NED", "m", length=3),
    }),
    "dvl": Section({
        "rate": _rate(5.0, "DVL (u, v, w over ground, body FRD)"),
        "noise": Field("float", 0.003, "noise sd floor per axis", "m/s", min=0.0),
        "noise_per_speed": Field("float", 0.002, "noise sd per m/s of speed, added to the floor", "1", min=0.0),
        "max_altitude": Field("float", 90.0, "bottom lock up to this altitude above the seabed (environment.water_depth - z)", "m", min=0.0),
        "dropout": Field("float", 0.02, "probability that a ping is lost", "1", min=0.0, max=1.0),
    }),
    "imu": Section({
        "rate": _rate(20.0, "IMU (gyro p, q, r; specific force fx, fy, fz, the mean over the period)"),
        "gyro_noise": Field("float", 1.75e-4, "gyro white-noise density (angle random walk)", "rad/s/sqrt(Hz)", min=0.0),
        "gyro_bias_walk": Field("float", 1e-5, "gyro bias random walk", "rad/s/sqrt(s)", min=0.0),
        "accel_noise": Field("float", 6e-4, "accelerometer white-noise density (velocity random walk)", "m/s^2/sqrt(Hz)", min=0.0),
        "accel_bias_walk": Field("float", 1e-4, "accelerometer bias random walk", "m/s^2/sqrt(s)", min=0.0),
    }),
    "heading": Section({
        "rate": _rate(10.0, "heading (AHRS / compass psi)"),
        "noise": Field("float", 0.0087, "white-noise sd", "rad", min=0.0),
        "bias_walk": Field("float", 1e-4, "bias random walk", "rad/sqrt(s)", min=0.0),
    }),
    "pressure": Section({
        "rate": _rate(10.0, "pressure depth (z of the CB)"),
        "noise": Field("float", 0.01, "white-noise sd", "m", min=0.0),
        "resolution": Field("float", 0.002, "quantisation step of the reading (0: none)", "m", min=0.0),
    }),
}


SPEC = Section({
    "name": Field("str", "", "scenario name (default: the file name)"),
    "description": Field("str", "", "one line on what the scenario shows"),
    "seed": Field("int", 1, "seed of every random stream (current, sensors, probability gain)", min=0),
    "duration": Field("float", 120.0, "simulated time", "s", min=1e-3, max=1e6),
    "dt": Field("float", 0.002, "physics time step", "s", min=1e-5, max=0.05),
    "vehicle": Section({
        "params": Field("table", {}, "overrides of models/remus100.toml by name, for the plant only (e.g. thrust_min = 0.0)"),
        "added_mass": Field("str", "exact", "added-mass integration", choices=("exact", "lagged")),
        "thruster": Field("str", "tilt_cone", "vectored thruster: 'tilt_cone' (the propeller axis "
                          "tilts at most tilt_max in any azimuth: the paper's three rods) or "
                          "'azimuthing' (gimbal yaw continuous, pitch +-90 deg)", choices=THRUSTERS),
        "damping": Field("str", "estimated", "damping terms: 'estimated' (Prestero's strip-theory "
                         "estimates, the table) or 'sea_trial' (his values adjusted to the sea trials, "
                         "models/remus100_sea_trial.toml; for the controller's model too)",
                         choices=tuple(DAMPING)),
        "effects": None,                 # from the effect registry: _effects_section()
    }),
    "initial": Section({
        "eta": Field("floats", [0.0, 0.0, 10.0, 0.0, 0.0, 0.0],
                     "x, y, z (NED, m), phi, theta, psi (rad)", "m, rad", length=6),
        "nu": Field("floats", [0.0] * 6, "u, v, w (m/s), p, q, r (rad/s), body FRD", "m/s, rad/s", length=6),
    }),
    "current": Section({
        "kind": Field("str", "none", "ocean current model", choices=CURRENT_KINDS),
        "mean": Field("floats", [0.0, 0.0, 0.0], "mean (or constant) NED water velocity", "m/s", length=3),
        "sigma": Field("floats", [0.0, 0.0, 0.0], "noise intensity per NED axis", "m/s/sqrt(s)", length=3, min=0.0),
        "mu": Field("float", 0.05, "Gauss-Markov inverse time constant", "1/s", min=1e-6),
        "limit": Field("float", 2.0, "clip of each NED component", "m/s", min=0.0),
    }),
    "sensors": Section({
        "position": _sensor(5.0, 0.05, 2, "x, y position fix", "m"),
        "depth": _sensor(10.0, 0.02, 1, "depth", "m"),
        "attitude": _sensor(50.0, 0.002, 3, "attitude (phi, theta, psi)", "rad"),
        "angular_rate": _sensor(50.0, 0.001, 3, "angular rate (p, q, r)", "rad/s"),
        "suite": Field("str", "ideal", "'ideal': the four channels above feed the controller; "
                       "'realistic': the USBL, DVL, IMU, heading and pressure channels below do "
                       "(attitude keeps roll and pitch)", choices=SUITES),
        **REALISTIC,
    }),
    "environment": Section({
        "water_depth": Field("float", 100.0, "depth of the seabed below the surface (the DVL's altitude is water_depth - z)", "m", min=0.0),
    }),
    "controller": _from_dataclass(AutopilotConfig, {
        "kind": Field("str", "probability_gain", "which controller drives the thruster ('none': open loop)",
                      choices=CONTROLLER_KINDS),
        "estimator": Field("str", "observer", "what the law runs on: 'observer' (the high-gain "
                           "observer on the fixes), 'filter' (the navigation filter's position and "
                           "velocity), 'filter_observer' (the filter's position, the observer's "
                           "velocity); the filter needs sensors.suite = 'realistic'", choices=ESTIMATORS),
        "design": _from_dataclass(DesignChoices),
        "model": Field("table", {}, "the controller's own model: overrides of models/remus100.toml "
                       "by name for the controller only (default: the table; never the plant's "
                       "vehicle.params)"),
    }),
    "reference": Section({
        "points": Field("rows", [[0.0, 0.0, 10.0]], "set-point, or polyline of [x, y, z] NED points", "m",
                        length=3, min_length=1),
        "speed": Field("float", 0.0, "speed of the reference along the polyline (0: hold the last point)", "m/s", min=0.0),
    }),
    "open_loop": Section({
        "body_wrench": Field("floats", [0.0] * 6, "constant body wrench X, Y, Z, K, M, N (FRD, about the CB), with controller.kind = 'none'", "N, N m", length=6),
        "thrust": Field("float", 0.0, "constant thrust command", "N"),
        "gimbal": Field("floats", [0.0, 0.0], "constant gimbal yaw, pitch command", "rad", length=2),
        "fins": Field("floats", [0.0] * 4, "constant fin commands: upper, lower rudder, port, starboard plane", "rad", length=4),
    }),
    "output": Section({
        "log_rate": Field("float", 50.0, "rate of the logged trajectory and recording", "Hz", min=0.1),
        "recording": Field("bool", True, "write recording.rrd"),
        "figures": Field("bool", True, "write figures/*.png"),
        "settle_band": Field("float", 0.5, "position error band that defines settling", "m", min=0.0),
        "max_speed": Field("float", 10.0, "speed above which the run counts as diverged", "m/s", min=0.0),
    }),
})


def _effects_section() -> Section:
    """vehicle.effects: one switch per registered effect (auv_mj.hydro.register_effect), so an
    effect added by a user is a scenario key without an edit here."""
    from .hydro import effects
    return Section({name: Field("bool", e.default, f"apply the {name.replace('_', ' ')} plugin"
                                if e.switch else f"add {e.doc}")
                    for name, e in effects().items()})


def _refresh_effects() -> None:
    SPEC.fields["vehicle"].fields["effects"] = _effects_section()


_refresh_effects()


def resolve(raw: dict, file=None, overrides: list[str] = ()) -> dict:
    """Validate raw TOML data (plus `KEY=VALUE` overrides) into a complete scenario."""
    _refresh_effects()               # effects registered since the last call are keys now
    data = apply_overrides(raw, list(overrides), SPEC)
    try:
        sc = validate(data, SPEC, file)
    except ConfigError as exc:       # name the --set that brought a bad value in, not the file
        for item in overrides:
            if item.split("=", 1)[0].strip() == exc.key.split("[")[0]:
                raise ConfigError(f"--set {item}", exc.key, exc.reason) from None
        raise
    if not sc["name"]:
        sc["name"] = Path(file).stem if file else "scenario"
    _check_parameter_names(sc, file, overrides)
    checked_vehicle(sc, file, overrides)
    from .runner import nominal_model
    try:                                     # the controller's own model, as the plant's
        model = nominal_model(sc)
    except ValueError as exc:
        raise ConfigError(_source(file, overrides, *(f"controller.model.{k}" for k in sc["controller"]["model"]))[0],
                          "controller.model", str(exc)) from None
    check_run(sc, file, overrides)
    if sc["controller"]["kind"] != "none":   # the controller checks its own cross-key rules
        import numpy as np

        from .reference import Path as ReferencePath
        from .runner import make_autopilot
        try:
            make_autopilot(sc, ReferencePath(sc["reference"]["points"]), np.random.default_rng(0),
                           model)
        except (ValueError, ArithmeticError) as exc:     # (overflow: gains beyond the float range)
            where = next((f"--set {o}" for o in reversed(list(overrides))
                          if o.split("=", 1)[0].strip().startswith("controller.")), file)
            raise ConfigError(where, "controller", str(exc) if isinstance(exc, ValueError) else
                              f"the gains overflow the floating-point range ({type(exc).__name__}: {exc})") from None
    return sc


# --- checks across keys, and of the model files, before anything is simulated ------------------

def _source(file, overrides, *keys) -> tuple[str | Path | None, str]:
    """(where, key) to blame for a rule over `keys`: the last --set of one of them if any
    (the value the user just typed), else the file, naming the first key."""
    for item in reversed(list(overrides)):
        k = item.split("=", 1)[0].strip()
        if k in keys:
            return f"--set {item}", k
    return file, keys[0]


def _check_parameter_names(sc: dict, file, overrides) -> None:
    """vehicle.params and controller.model name entries of models/remus100.toml."""
    from . import params as params_mod
    try:
        known = params_mod.defaults()
    except Exception:           # noqa: BLE001 - a broken table is reported by checked_vehicle
        return
    for section, table in (("vehicle.params", sc["vehicle"]["params"]),
                           ("controller.model", sc["controller"]["model"])):
        for name in table:
            if name not in known:
                where, _ = _source(file, overrides, f"{section}.{name}")
                raise ConfigError(where, f"{section}.{name}", "unknown parameter of models/remus100.toml")


def _walk(spec: Section, sc: dict, prefix=""):
    for name, f in spec.fields.items():
        if isinstance(f, Section):
            yield from _walk(f, sc[name], prefix + name + ".")
        else:
            yield prefix + name, f, sc[name]


def check_name(name: str, file, overrides) -> None:
    """The name becomes a folder (out/<name>, a campaign's DIR/<name>): one plain path part."""
    bad = (not name.strip() or name in (".", "..") or any(c in name for c in '/\\\0')
           or name.startswith("-") or any(ord(c) < 32 for c in name))
    if bad:
        where, key = _source(file, overrides, "name")
        raise ConfigError(where, key, f"{name!r} cannot name an output folder: use letters, digits, "
                          "'_', '-' or '.', without '/' and not '.' or '..'")


def check_run(sc: dict, file, overrides=()) -> None:
    """Rules across keys: rates positive and whole numbers of physics steps, the current's
    mean within its clip."""
    check_name(sc["name"], file, overrides)
    dt = sc["dt"]
    for key, f, value in _walk(SPEC, sc):
        if f.unit == "Hz" and f.kind == "float" and not value > 0:
            where, k = _source(file, overrides, key)
            raise ConfigError(where, k, f"must be > 0 Hz, got {value}")
    rates = [("output.log_rate", sc["output"]["log_rate"]), ("controller.rate", sc["controller"]["rate"])]
    for key, rate in rates:
        n = 1.0 / (rate * dt)
        where, k = _source(file, overrides, key, "dt")
        if n < 1.0 - 1e-9:
            raise ConfigError(where, k, f"{key} = {rate:g} Hz must not exceed the physics rate "
                              f"1/dt = {1 / dt:g} Hz")
        if abs(n - round(n)) > 1e-6 * n:
            raise ConfigError(where, k, f"1/({key} * dt) = 1/({rate:g} Hz * {dt:g} s) = {n:g} must be a "
                              f"whole number of physics steps (e.g. dt = {1 / (rate * max(1, round(n))):g} s)")
    _check_sensors(sc, file, overrides)
    if len(sc["controller"]["P_range"]) not in (0, 2):   # (the schema's floats have one length)
        where, k = _source(file, overrides, "controller.P_range")
        raise ConfigError(where, k, f"expected [] or [P1, P2], got {len(sc['controller']['P_range'])} numbers")
    cur = sc["current"]
    if cur["kind"] != "none":
        for i, v in enumerate(cur["mean"]):
            if abs(v) > cur["limit"]:
                where, k = _source(file, overrides, "current.mean", "current.limit")
                raise ConfigError(where, k, f"current.mean[{i}] = {v:g} m/s exceeds current.limit = "
                                  f"{cur['limit']:g} m/s (each NED component is clipped to the limit)")


def _check_sensors(sc: dict, file, overrides) -> None:
    """The realistic suite's rules across keys: a latency within the run, a DVL range, the
    vehicle above the seabed, the navigation filter only on the realistic suite."""
    sen, est = sc["sensors"], sc["controller"]["estimator"]
    if est != "observer" and sen["suite"] != "realistic":
        where, k = _source(file, overrides, "controller.estimator", "sensors.suite")
        raise ConfigError(where, k, f"controller.estimator = {est!r} runs the navigation filter, "
                          "which needs sensors.suite = 'realistic' (the IMU, DVL and USBL channels)")
    if sen["suite"] != "realistic":
        return
    lat = sen["usbl"]["latency"]
    if lat >= sc["duration"]:
        where, k = _source(file, overrides, "sensors.usbl.latency", "duration")
        raise ConfigError(where, k, f"sensors.usbl.latency = {lat:g} s must be shorter than the run "
                          f"(duration = {sc['duration']:g} s): no fix would ever arrive")
    if not sen["dvl"]["max_altitude"] > 0.0:
        where, k = _source(file, overrides, "sensors.dvl.max_altitude")
        raise ConfigError(where, k, "must be > 0 m (the DVL would never have bottom lock)")
    z0, depth = sc["initial"]["eta"][2], sc["environment"]["water_depth"]
    if not 0.0 <= z0 < depth:
        where, k = _source(file, overrides, "environment.water_depth", "initial.eta")
        raise ConfigError(where, k, f"the vehicle starts at z = {z0:g} m, not between the surface "
                          f"and the seabed at environment.water_depth = {depth:g} m")


def checked_vehicle(sc: dict, file, overrides=()):
    """The parameter table with the scenario's overrides, and the MuJoCo model built from it:
    an error in models/ names that file, an error of the overrides the scenario or --set."""
    from . import model, params as params_mod, paths
    try:
        params_mod.check(params_mod.defaults())
    except KeyError as exc:
        raise ConfigError(params_mod.PARAMS_FILE, str(exc.args[0]), "missing entry") from None
    except ValueError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(params_mod.PARAMS_FILE, "", str(exc)) from None
    damping = sc["vehicle"]["damping"]
    variant = params_mod.DAMPING[damping]
    if variant is not None:                  # the variant's file: its entries, then the table's rules
        try:
            load_params(thruster=sc["vehicle"]["thruster"], damping=damping)
        except ConfigError:
            raise
        except ValueError as exc:
            raise ConfigError(variant, "", str(exc)) from None
    where = file
    for item in overrides:
        if item.split("=", 1)[0].strip().startswith("vehicle.params."):
            where = f"--set {item}"
    try:
        params = load_params(sc["vehicle"]["params"], sc["vehicle"]["thruster"], sc["vehicle"]["damping"])
    except ValueError as exc:
        raise ConfigError(where, "vehicle.params", str(exc)) from None
    xml = paths.MODEL_XML
    try:
        import mujoco
        mujoco.MjSpec.from_file(str(xml)).compile()
    except Exception as exc:     # noqa: BLE001 - mujoco raises ValueError (and others) for a bad file
        raise ConfigError(xml, "", f"the vehicle model does not load: {exc}") from None
    try:
        model.build_model(params, dt=sc["dt"], xml_path=xml)
    except ValueError as exc:
        raise ConfigError(where, "vehicle.params", str(exc)) from None
    return params


def find(name_or_path: str | Path) -> Path:
    """A scenario path as given, or a shipped scenario by name (with or without .toml)."""
    p = Path(name_or_path)
    if p.exists():
        return p
    for cand in (SCENARIOS_DIR / p, SCENARIOS_DIR / f"{p}.toml"):
        if cand.exists():
            return cand
    raise ConfigError(p, "", "no such scenario file (auv-mj list shows the shipped ones)")


def load(name_or_path: str | Path, overrides: list[str] = (), seed: int | None = None) -> dict:
    path = find(name_or_path)
    raw = load_toml(path)
    if not raw:
        raise ConfigError(path, "", "the file is empty (no keys): was it truncated? A scenario names at "
                          "least what it changes from the defaults (scenarios/README.md)")
    if seed is not None:                         # checked like the file's `seed` key
        seed = SPEC.fields["seed"].check(seed, "--seed", "seed")
    if {"plant", "synthesis"} <= set(raw):       # the paper's example has its own schema
        raise ConfigError(path, "", "this is a scenario of the paper's example, not of the vehicle: "
                          f"run it with `auv-mj paper --scenario {path}`")
    sc = resolve(raw, path, overrides)
    if seed is not None:
        sc["seed"] = int(seed)
    return sc


def shipped() -> list[Path]:
    """The vehicle scenarios in scenarios/ (the paper's example has its own schema)."""
    return sorted(p for p in SCENARIOS_DIR.glob("*.toml") if p.stem != "paper_example")


README = SCENARIOS_DIR / "README.md"
_MARK = "<!-- keys: generated by auv_mj.scenario.write_readme() -->\n"


def readme_table() -> str:
    """The key reference of scenarios/README.md, from SPEC (a test keeps the file in step)."""
    from .schema import describe
    rows = ["| key | type | unit | default | meaning |", "|---|---|---|---|---|"]
    for key, kind, unit, default, doc in describe(SPEC):
        rows.append(f"| `{key}` | {kind} | {unit} | `{default}` | {doc.replace('|', '/')} |")
    return "\n".join(rows) + "\n"


def write_readme() -> None:
    text = README.read_text()
    README.write_text(text[: text.index(_MARK) + len(_MARK)] + readme_table())
