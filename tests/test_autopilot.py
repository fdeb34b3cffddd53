"""The vehicle autopilot (auv_mj/control/autopilot.py): the stages together, the probability gain,
the controller's own model, and short closed loops that a do-nothing controller fails."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import auv_mj
from auv_mj import runner, scenario
from auv_mj.control.autopilot import Autopilot, AutopilotConfig
from auv_mj.control.design import DesignChoices
from auv_mj.control.nominal import NominalModel
from auv_mj.params import load_params
from auv_mj.reference import Path
from auv_mj.schema import ConfigError

MODEL = NominalModel.from_params(load_params())
DT = 0.05


def readings(pos=(0.0, 0.0, 10.0), att=(0.0, 0.0, 0.0), rate=(0.0, 0.0, 0.0)):
    return {"position": np.array(pos[:2], float), "depth": np.array(pos[2:3], float),
            "attitude": np.array(att, float), "angular_rate": np.array(rate, float)}


def pilot(kind="backstepping", model=MODEL, seed=0, **cfg):
    return Autopilot(model, AutopilotConfig(kind=kind, **cfg), Path([[0.0, 0.0, 10.0]]),
                     np.random.default_rng(seed))


@pytest.mark.parametrize("cls", [AutopilotConfig, DesignChoices])
def test_every_config_field_is_documented_with_a_plain_default(cls):
    for f in dataclasses.fields(cls):
        assert f.metadata.get("doc") and "unit" in f.metadata, f.name
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        if dataclasses.is_dataclass(default):
            continue
        assert isinstance(default, (float, int, str, bool, list)), f.name


def test_design_choices_are_at_most_ten():
    assert len(dataclasses.fields(DesignChoices)) <= 10


# --- the probability gain gates the thruster ------------------------------------------------
def test_thrust_is_exactly_zero_when_xi_is_zero_and_K0_is_zero():
    ap = pilot("probability_gain", P=0.0, K0=0.0, Ku=1.0)
    for k in range(100):   # a position error and a turn rate: the law wants force and moment
        out = ap.step(k * DT, readings(pos=(2.0, -1.0, 11.0), rate=(0.0, 0.0, 0.05)))
        assert out.xi == 0.0
        assert out.command.thrust == 0.0
    # the observer was fed the applied acceleration, which is zero (B - W = 0), not the law's
    assert ap.a_applied == [0.0, 0.0, 0.0]


def test_duty_cycle_tracks_P():
    ap = pilot("probability_gain", P=0.75)
    xi = [ap.step(k * DT, readings(pos=(1.0, 0.0, 10.0))).xi for k in range(2000)]
    assert abs(np.mean(xi) - 0.75) < 0.03


def _held_against(ap, d0: float, n: int = 6000) -> float:
    """A point mass driven north by what the pilot applies (its own actuator model: the
    acceleration it tells its observer) plus a steady disturbance d0 (m/s^2): the mean position
    over the second half of n periods, m."""
    x, v, xs = 0.0, 0.0, []
    for k in range(n):
        ap.step(k * DT, readings(pos=(x, 0.0, 10.0)))
        a = ap.a_applied[0] + d0
        x += v * DT + 0.5 * a * DT * DT
        v += a * DT
        xs.append(x)
    return float(np.mean(xs[n // 2:]))


def test_the_gated_loop_settles_against_a_steady_disturbance_where_the_analysis_puts_it():
    # the observer is told what the gated thruster applies: off at xi = 0, with the law and the
    # disturbance's feed-forward -d^ alike, so the feed-forward's mean is P d0 and the law makes
    # up the rest, P k1 l1 = -(1 - P) d0: l1 = 0.212 m at P = 0.5, d0 = -0.01 m/s^2 (the
    # along-current offset of docs/control.md history 35). Continuous, the offset is nil.
    d0, P = -0.01, 0.5
    ap = pilot("probability_gain", P=P, K0=0.0, Ku=1.0, seed=3)
    expected = (1.0 - P) * d0 / (P * ap.gains.k1)
    assert _held_against(ap, d0) == pytest.approx(expected, rel=0.1)
    assert abs(_held_against(pilot("backstepping"), d0)) < 0.1 * abs(expected)
    # a do-nothing pilot drifts off with the disturbance
    assert _held_against(pilot("probability_gain", P=0.0, K0=0.0, Ku=1.0), d0) < -1.0


def test_a_displaced_vehicle_is_pushed_back_and_a_centred_one_is_left_alone():
    ap = pilot("backstepping")
    for k in range(40):
        out = ap.step(k * DT, readings(pos=(1.0, 0.0, 10.0)))   # 1 m north of the set-point
    assert out.accel_cmd[0] < 0.0                   # back south
    ap = pilot("backstepping")
    for k in range(40):
        out = ap.step(k * DT, readings())
    assert np.all(np.abs(out.accel_cmd) < 1e-9)


def test_saturation_is_counted():
    ap = pilot("backstepping")
    outs = [ap.step(k * DT, readings(pos=(500.0, 0.0, 10.0))) for k in range(20)]
    assert all(o.saturated for o in outs)
    assert ap.n_saturated == ap.n_steps == 20


def test_pid_integral_does_not_wind_up_while_clipped():
    ap = pilot("pid")
    for k in range(400):          # 20 s with a 100 m error: the output is clipped throughout
        ap.step(k * DT, readings(pos=(100.0, 0.0, 10.0)))
    assert abs(ap.pid_integral[0]) < 1.0            # 100 m * 20 s = 2000 if it wound up


# --- the controller's own model -------------------------------------------------------------
def test_the_autopilot_refuses_the_plant_parameters():
    with pytest.raises(TypeError, match="NominalModel"):
        Autopilot(auv_mj.Vehicle().params, AutopilotConfig(), Path([[0, 0, 10]]),
                  np.random.default_rng(0))


def test_controller_model_overrides_reach_the_controller_only():
    sc = scenario.load("station_keeping", ["controller.model.Y_vdot=-50.0",
                                           "controller.model.N_vdot=1.93"])
    assert runner.nominal_model(sc).m_axis[1] == pytest.approx(30.48 + 50.0)
    sim = runner.Simulation(sc)
    assert sim.vehicle.params["Y_vdot"] == -35.5           # the plant is the table
    # and the plant's own overrides never reach the controller
    sc = scenario.load("station_keeping", ["vehicle.params.thrust_max=10.0"])
    assert runner.nominal_model(sc).thrust_max == 30.0
    # the damping variant is what the vehicle is declared to be: the controller's model has it
    # too, and its own overrides on top
    sc = scenario.load("station_keeping", ["vehicle.damping=sea_trial", "controller.model.Z_ww=-900.0"])
    nm = runner.nominal_model(sc)
    assert nm.Y_vv == -1310.0 and nm.Z_ww == -900.0
    assert runner.Simulation(sc).params["Z_ww"] == -1310.0


@pytest.mark.parametrize("override, key", [
    ("controller.model.not_a_parameter=1.0", "controller.model.not_a_parameter"),
    ("controller.model.m=-3.0", "controller.model"),
    ("vehicle.params.tilt_max=0.0", "vehicle.params"),
    ("vehicle.params.tilt_max=1.7", "vehicle.params"),
    ("controller.model.tilt_max=2.0", "controller.model"),
    ("controller.model.Y_vv=131.0", "controller.model"),         # drag with the sign flipped
    ("vehicle.params.X_uu=1.62", "vehicle.params"),
    ("vehicle.thruster=gimbal", "vehicle.thruster"),
    ("vehicle.damping=wet", "vehicle.damping"),
    ("controller.design.position_bandwidth=0", "controller.design.position_bandwidth"),
])
def test_bad_controller_and_thruster_input_names_the_key(override, key):
    with pytest.raises(ConfigError) as exc:
        scenario.load("station_keeping", [override])
    assert exc.value.key == key


@pytest.mark.parametrize("name", ["X_uu", "Z_ww", "Y_uv", "N_uudr", "M_uuds", "zg", "x_prop"])
def test_a_controller_model_it_cannot_be_built_on_is_refused_on_load_naming_the_parameter(name):
    """A zero the controller divides by (or no righting moment, a thruster not aft) ended the
    run at its first step as a ZeroDivisionError reported as divergence."""
    with pytest.raises(ConfigError) as exc:
        scenario.load("station_keeping", [f"controller.model.{name}=0.0"])
    assert exc.value.key == "controller.model" and repr(name) in str(exc.value)


def test_a_run_writes_its_derived_gains(tmp_path):
    import json
    from auv_mj.outputs import write
    sc = scenario.load("station_keeping", ["duration=2"])
    sc["output"]["recording"] = sc["output"]["figures"] = False
    write(tmp_path, runner.run(sc))
    g = json.loads((tmp_path / "gains.json").read_text())
    assert g["law_omega"] == sc["controller"]["design"]["position_bandwidth"]
    roots = np.roots([1.0, g["k2"], g["k1"]])
    assert abs(roots).min() == pytest.approx(g["law_omega"])
    assert g["nominal_model"]["m_axis"][1] == pytest.approx(30.48 + 35.5)


# --- short closed loops a do-nothing controller fails ---------------------------------------
def short(name, over, duration):
    sc = scenario.load(name, [f"duration={duration}", *over])
    sc["output"]["recording"] = sc["output"]["figures"] = False
    return runner.run(sc)


@pytest.mark.parametrize("thruster", ["tilt_cone", "azimuthing"])
def test_the_vehicle_is_brought_back_to_the_point_against_the_current(thruster):
    """Started 1.5 m off the set-point in a 0.2 m/s current: after 90 s it is within 0.5 m.
    Doing nothing, the current carries it 18 m away."""
    r = short("station_keeping", [f"vehicle.thruster={thruster}", "initial.eta=[1.5,0.0,10.0,0.0,0.0,3.1416]"], 90.0)
    err = np.linalg.norm(r.log[:, 1:4] - r.log[:, [runner.COL[k] for k in ("x_ref", "y_ref", "z_ref")]], axis=1)
    assert r.diverged is None
    assert err[0] > 1.4 and err[-1] < 0.5, err[-1]


# --- the observer told the hull's side force at the current filter's current (history 25) ----
FIXES = {"position": (5.0, 0.05), "depth": (10.0, 0.02)}


def test_holding_station_the_observer_is_told_the_hull_side_force_at_the_filtered_current():
    P = load_params()
    ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"), Path([[0.0, 0.0, 10.0]]),
                   np.random.default_rng(0), fixes=FIXES)
    ap.step(0.0, readings())
    assert ap.current_filter is not None and ap._side_told == 0.0   # no current known yet
    ap.current_filter.x[4:6] = (0.0, 0.2)     # 0.2 m/s toward east, across the north-facing hull
    ap.step(DT, readings())
    # at the observer's velocity and the filter's current after this period's fix (the inputs),
    # across the hull (body y = east): u = v_N - c_N, s = v_E - c_E; hovering (w = 0), no
    # rotation, no rudder yet: Y = Y_uv |u| s + Y_vv |s| s, pushing the hull east with the water
    v, c = ap.observer.v, ap.current_filter.current
    assert c[1] == pytest.approx(0.2, abs=0.01)
    u, s = v[0] - c[0], v[1] - c[1]
    Y = P["Y_uv"] * abs(u) * s + P["Y_vv"] * abs(s) * s
    assert Y > 4.0
    assert ap._side_told == pytest.approx(Y, rel=1e-9)
    # ... and the acceleration the observer integrates over the period carries it (east)
    a_east_thrust = ap._cf_input[0][1]
    assert ap.a_applied[1] - a_east_thrust == pytest.approx(Y / MODEL.m_axis[1], rel=1e-9)


def test_in_transit_no_side_force_is_told_and_without_a_fix_data_sheet_there_is_no_filter():
    ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"),
                   Path([[0.0, 0.0, 10.0], [50.0, 0.0, 10.0]], speed=1.0),
                   np.random.default_rng(0), fixes=FIXES)
    ap.step(0.0, readings())
    ap.current_filter.x[4:6] = (0.0, 0.2)
    for k in range(1, 20):
        ap.step(k * DT, readings(pos=(k * DT, 0.0, 10.0)))
        assert ap._side_told == 0.0
    assert pilot().current_filter is None


def test_holding_station_the_guidance_lies_in_the_filtered_current_not_the_force_inversion():
    """On fixes with a data sheet the guidance gets the current filter's current and the flow
    along the hull through it (history 26); in transit, and without the filter, the force
    inversion's (FlowEstimate)."""
    seen = []

    def spy(ap):
        step = ap.guidance.step

        def wrapped(F, psi, theta, v_ref, c_hat, u_r, *a, **k):
            seen.append((tuple(c_hat[:2]), u_r))
            return step(F, psi, theta, v_ref, c_hat, u_r, *a, **k)
        ap.guidance.step = wrapped
        return ap

    ap = spy(Autopilot(MODEL, AutopilotConfig(kind="backstepping"), Path([[0.0, 0.0, 10.0]]),
                       np.random.default_rng(0), fixes=FIXES))
    ap.step(0.0, readings())
    ap.current_filter.x[4:6] = (-0.3, 0.1)     # a current from ahead of the north-facing hull
    ap.step(DT, readings())
    c, v = ap.current_filter.current, ap.observer.v
    assert seen[-1][0] == pytest.approx(c, abs=0.0) and abs(c[0] + 0.3) < 0.01
    assert seen[-1][1] == pytest.approx(abs(v[0] - c[0]), rel=1e-12)      # facing north
    assert ap.flow_estimate.current[:2] != pytest.approx(c, abs=0.1)
    assert ap.guidance.filtered
    # in transit: the force inversion's
    ap = spy(Autopilot(MODEL, AutopilotConfig(kind="backstepping"),
                       Path([[0.0, 0.0, 10.0], [50.0, 0.0, 10.0]], speed=1.0),
                       np.random.default_rng(0), fixes=FIXES))
    ap.step(0.0, readings())
    ap.current_filter.x[4:6] = (-0.3, 0.1)
    ap.step(DT, readings(pos=(DT, 0.0, 10.0)))
    assert seen[-1][0] == pytest.approx(ap.flow_estimate.current[:2], abs=0.0)
    assert not ap.guidance.filtered


def test_holding_station_in_flight_the_yaw_loop_follows_the_flow_above_the_flights_onset():
    """On the current filter, the yaw loop's factor is max(1, u_w / u_c) on the guidance's flow
    speed of the last period (u_c where flight begins, NominalModel.branch_speed): the crab
    carries the law's lateral force there (design.py). Hovering and in transit it is the
    schedule's factor lambda, and the pitch loop keeps lambda throughout."""
    uc = MODEL.branch_speed(DesignChoices().pitch_max)
    for current, want_above in ((0.5, True), (0.1, False)):
        ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"), Path([[0.0, 0.0, 10.0]]),
                       np.random.default_rng(0), fixes=FIXES)
        ap.step(0.0, readings())
        for k in range(1, 4):
            ap.current_filter.x[4:6] = (-current, 0.0)     # from ahead of the north-facing hull
            u_w = ap.guidance.u_w
            ap.step(k * DT, readings())
        assert ap.guidance.filtered and ap.attitude.scale == 1.0
        assert u_w >= current - 0.01
        if want_above:
            assert ap.attitude.yaw_scale == pytest.approx(u_w / uc, rel=1e-12)
            assert ap.attitude.yaw_scale > 1.7
        else:
            assert ap.attitude.yaw_scale == 1.0
    ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"),
                   Path([[0.0, 0.0, 10.0], [50.0, 0.0, 10.0]], speed=1.0),
                   np.random.default_rng(0), fixes=FIXES)
    ap.step(0.0, readings())
    ap.current_filter.x[4:6] = (-0.5, 0.0)
    ap.step(DT, readings(pos=(DT, 0.0, 10.0)))
    lam = 1.0 / MODEL.crossover_speed                      # the schedule at the path's 1 m/s
    assert not ap.guidance.filtered
    assert ap.attitude.yaw_scale == ap.attitude.scale == pytest.approx(lam, rel=1e-12)
    # the first period on the filter after one off it (a path's end, the DVL back) does not
    # take the last period's flow speed, which was the force inversion's
    ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"), Path([[0.0, 0.0, 10.0]]),
                   np.random.default_rng(0), fixes=FIXES)
    ap.step(0.0, readings())
    ap.guidance.filtered, ap.guidance.u_w = False, 1.0
    ap.step(DT, readings())
    assert ap.guidance.filtered and ap.attitude.yaw_scale == 1.0


def test_on_the_dvl_the_current_filter_reads_its_velocities_and_lets_go_off_bottom_lock():
    """The realistic suite's data sheet is the DVL's: the current filter is corrected with its
    body velocity over ground turned to NED (a hull facing east moving ahead: v_E), never with
    the position (the navigation filter's, not a fix), and the guidance uses it until no
    velocity has come for the disturbance estimate's time constant (1 / (disturbance_ratio
    omega_p), 3.8 s), then the force inversion's again."""
    ch = DesignChoices()
    stale = 1.0 / (ch.disturbance_ratio * ch.position_bandwidth)
    ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"), Path([[0.0, 0.0, 10.0]]),
                   np.random.default_rng(0), fixes={"velocity": (5.0, 0.003, 0.01)})
    att = (0.0, 0.0, math.pi / 2)                # facing east
    r0 = readings(att=att)
    r0["velocity"] = np.array([0.1, 0.0, 0.0])   # body FRD over ground
    ap.step(0.0, r0, {k: 0.0 for k in ("position", "depth", "attitude", "angular_rate", "velocity")})
    cf = ap.current_filter
    assert cf is not None and cf.fix_var is None
    t, k = 0.0, 0
    while t < 10.0:
        k += 1
        t = k * DT
        r = readings(att=att)                    # at the reference: the law asks next to nothing
        r["velocity"] = np.array([0.1, 0.0, 0.0])
        stamps = {"position": t, "depth": t, "attitude": t, "angular_rate": t,
                  "velocity": math.floor(t / 0.2 + 1e-9) * 0.2}   # the DVL at 5 Hz
        ap.step(t, r, stamps)
    assert cf.x[3] == pytest.approx(0.1, abs=0.01) and abs(cf.x[2]) < 0.01
    # its position is the velocity's integral (~ 1 m east), not the readings' (0, 0)
    assert math.hypot(cf.x[0], cf.x[1] - 1.0) < 0.2 and ap.guidance.filtered
    last = math.floor(t / 0.2 + 1e-9) * 0.2
    filtered = []
    while t < 20.0:                              # off bottom lock: the last reading held
        k += 1
        t = k * DT
        ap.step(t, r, {"position": t, "depth": t, "attitude": t, "angular_rate": t,
                       "velocity": last})
        filtered.append((t - last, ap.guidance.filtered))
    assert all(f == (dt <= stale) for dt, f in filtered if abs(dt - stale) > 1e-6), filtered
    assert filtered[0][1] and not filtered[-1][1]


def test_before_the_position_is_known_the_hull_holds_its_attitude_and_the_reference_speed():
    """Navigation still acquiring (no position): `step` gives nothing, `hold` steers along the
    reference's velocity with level pitch and the thrust for the nominal drag at its speed
    (|X_uu| U^2); yawed off it, the moment turns the hull back; once `step` has run, none."""
    ap = Autopilot(MODEL, AutopilotConfig(kind="backstepping"),
                   Path([[0.0, 0.0, 10.0], [100.0, 0.0, 10.0]], speed=1.0),
                   np.random.default_rng(0))
    on_course = readings()
    on_course["position"] = on_course["depth"] = None
    assert ap.step(1.0, on_course) is None
    cmd = ap.hold(1.0, on_course)
    assert cmd is not None and cmd.fins == pytest.approx([0.0] * 4, abs=1e-12)
    assert cmd.thrust == pytest.approx(abs(MODEL.X_uu) * 1.0 ** 2, rel=1e-9)  # with way on
    blind = readings(att=(0.0, 0.0, 0.3))           # heading 0.3 rad east of the path (north)
    blind["position"] = blind["depth"] = None
    cmd = ap.hold(1.0, blind)
    # a port (negative) yaw moment, made by the rudders first: N_uudr u^2 dr < 0
    assert MODEL.N_uudr * cmd.fins[0] < 0
    assert ap.hold(1.0, {"attitude": None, "angular_rate": None}) is None
    ap.step(1.1, readings())
    assert ap.hold(1.2, blind) is None


def test_a_hull_launched_with_way_on_keeps_its_course_while_navigation_acquires():
    """The realistic waypoints start at 1 m/s; the navigation filter waits for three agreeing
    USBL fixes. With the tail and fins idle until then, the hull yawed 1.4 rad off its course,
    stopped and drifted 4 m across it (rms cross-track 1.23 m on the shipped seed, 1.18 on
    seed 12); holding attitude and speed, 0.31 and 0.32 m (seeds 1-4, 11, 12: 1.08-1.28 ->
    0.29-0.37). A vehicle left to drift is left behind at once."""
    for seed in (3, 12):
        r = runner.run(scenario.load("waypoints_usbl_dvl", ["output.recording=false"], seed=seed))
        assert r.diverged is None
        assert r.metrics["rms_cross_track_error_m"] < 0.5, (seed, r.metrics["rms_cross_track_error_m"])
