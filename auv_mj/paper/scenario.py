"""Schema of the paper-reproduction scenario (scenarios/paper_example.toml), via auv_mj.schema."""

from __future__ import annotations

from pathlib import Path

from ..schema import ConfigError, Field, Section, apply_overrides, load_toml, validate

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIO = "scenarios/paper_example.toml"

SCHEMA = Section({
    "plant": Section({
        "coefficient": Field("float", 0.1, "c in eq. (41): f and g terms are c l1 l2, c l2 sin l1",
                             min=0.0),
        "noise_scale": Field("float", 1.0, "multiplies g (0: deterministic)", min=0.0),
        "initial": Field("floats", [5.0, 0.0], "[l1, l2] at t = 0", length=2),
    }, optional=True),
    "observer": Section({
        "H": Field("float", 9.9609, "high gain H of eq. (12) (the paper's stated H1*)",
                   min=1e-9),
        "K1": Field("float", 1.0, "observer gain K1", min=1e-9),
        "K2": Field("float", 1.0, "observer gain K2", min=1e-9),
        "initial": Field("floats", [0.0, 0.0], "[l1^, l2^] at t = 0", length=2),
    }, optional=True),
    "synthesis": Section({
        "Cf": Field("float", 0.1, "growth bound of f (Assumption 3)", min=0.0),
        "Cg": Field("float", 0.1, "growth bound of g (Assumption 3)", min=0.0),
        "l1_sq": Field("float", 1.0, "constant standing for l1^2 in b1 of eq. (22); eq. (45) uses 1",
                       min=0.0),
    }, optional=True),
    "backstepping": Section({
        "beta": Field("float", 1.0, "u = -beta H b2 z2: 1 is eq. (26), >= 2 the inverse-optimal eq. (32)",
                      min=1.0),
    }, optional=True),
    "probability_gain": Section({
        "K0": Field("float", 0.0, "gain applied when xi = 0"),
        "Ku": Field("float", 1.0, "extra gain applied when xi = 1"),
        "period": Field("float", 0.005, "control period: xi is drawn once per period and held",
                        unit="s", min=1e-9),
        "schedule": Field("str", "random_uniform", "P(t): constant, table or random_uniform",
                          choices=("constant", "table", "random_uniform")),
        "P": Field("float", 0.75, "P for schedule = constant", min=0.0, max=1.0),
        "P1": Field("float", 0.5, "lower bound of P for random_uniform", min=0.0, max=1.0),
        "P2": Field("float", 1.0, "upper bound of P for random_uniform", min=0.0, max=1.0),
        "table_t": Field("floats", [0.0, 20.0], "times of the P table (increasing)", unit="s", min_length=1),
        "table_P": Field("floats", [1.0, 0.5], "P at table_t, linear in between", min=0.0, max=1.0,
                         min_length=1),
    }, optional=True),
    "pid": Section({
        "kp": Field("float", 3.0, "proportional gain", unit="1/s^2"),
        "ki": Field("float", 1.0, "integral gain", unit="1/s^3"),
        "kd": Field("float", 3.0, "derivative gain (on the measurement)", unit="1/s"),
        "u_max": Field("float", 4.0, "output saturation |u| <= u_max", unit="m/s^2", min=1e-9),
        "derivative_tau": Field("float", 0.05, "derivative filter time constant", unit="s", min=0.0),
    }, optional=True),
    "simulation": Section({
        "duration": Field("float", 20.0, "simulated time", unit="s", min=1e-9),
        "dt": Field("float", 1e-4, "Euler-Maruyama step", unit="s", min=1e-9),
        "record_dt": Field("float", 1e-3, "sampling of the written trajectories", unit="s", min=1e-9),
        "seed": Field("int", 1, "seed of the noise and Bernoulli generators", min=0),
        "runs": Field("int", 1, "Monte-Carlo paths (seeds)", min=1),
        "u_max": Field("float", 0.0, "0: unsaturated (the paper); > 0 clips the backstepping and "
                       "probability-gain u to +-u_max and labels the outputs 'saturated'",
                       unit="m/s^2", min=0.0),
        "settling_band": Field("float", 0.02, "settling band, fraction of |l1(0)|", min=1e-9, max=1.0),
        "active_threshold": Field("float", 0.1, "|u| above this counts as 'active' (active_time_s)", min=0.0),
    }, optional=True),
})


def validate_scenario(data: dict, file=None) -> dict:
    """Schema check plus the cross-key rules the schema cannot express."""
    sc = validate(data, SCHEMA, file)
    pg, sim = sc["probability_gain"], sc["simulation"]
    if pg["P1"] > pg["P2"]:
        raise ConfigError(file, "probability_gain.P1", f"must be <= P2 ({pg['P2']}), got {pg['P1']}")
    if len(pg["table_t"]) != len(pg["table_P"]):
        raise ConfigError(file, "probability_gain.table_P", "must have as many entries as table_t")
    if any(b <= a for a, b in zip(pg["table_t"], pg["table_t"][1:])):
        raise ConfigError(file, "probability_gain.table_t", "times must be strictly increasing")
    if 1.0 < sc["backstepping"]["beta"] < 2.0:
        raise ConfigError(file, "backstepping.beta", "must be 1 (eq. 26) or >= 2 (eq. 32)")
    dt = sim["dt"]
    for key, value in (("simulation.duration", sim["duration"]), ("simulation.record_dt", sim["record_dt"]),
                       ("probability_gain.period", pg["period"])):
        n = value / dt
        if round(n) < 1 or abs(n - round(n)) > 1e-6 * n:
            raise ConfigError(file, key, f"must be a whole multiple of simulation.dt ({dt}), got {value}")
    return sc


def resolve(raw: dict, file=None, overrides=()) -> dict:
    """`KEY=VALUE` overrides applied to raw scenario data, then validated (errors name `file`)."""
    return validate_scenario(apply_overrides(raw, list(overrides), SCHEMA), file)


def load_scenario(path: str | Path = REPO_ROOT / DEFAULT_SCENARIO) -> dict:
    return validate_scenario(load_toml(path), path)


def resolve_scenario(name: str | Path) -> Path:
    """`name` as given if it exists (or is absolute), else relative to the repository root."""
    path = Path(name)
    if path.exists() or path.is_absolute():
        return path
    in_repo = REPO_ROOT / name
    return in_repo if in_repo.exists() else path
