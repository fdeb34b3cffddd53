"""Closed-loop regression at full length, through the one runner, on shipped and held-out seeds.

The bounds are regression bounds for the tilt-cone loop of issue 9, set from the 8-seed campaigns
(README "Results, measured") with margin, not fitted to a seed: where the issue's target is met
the bound is the target; where it is not (weak currents, transit corners: docs/control.md) the
bound says what the loop holds today and the README says that the target is not met. Every
test fails for a controller that does nothing: the 0.2 m/s current carries a drifting vehicle
60 m in 300 s, the still-water wander 3-5 m (second half, seeds 3 and 13), and the moving
reference leaves it behind at once."""

import sys
from pathlib import Path

import numpy as np
import pytest

from auv_mj import runner, scenario

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import loop_equilibrium  # noqa: E402  (an analysis tool, not a package)
from control_campaigns import current, station_error  # noqa: E402  (the tables' row and metric)


def _run(name, seed=None, overrides=()):
    sc = scenario.load(name, overrides=list(overrides), seed=seed)
    sc["output"]["recording"] = sc["output"]["figures"] = False
    return runner.run(sc)


@pytest.mark.parametrize("name, seed, overrides", [
    ("station_keeping", None, ()),                                  # shipped seed
    ("station_keeping", 11, ()),                                    # held out (campaigns: 1-8)
    ("station_keeping_continuous", None, ()),
    ("station_keeping_pid", None, ()),
    ("station_keeping", 12, ("current.mean=[0.5,0.0,0.0]",)),      # flight, held-out seed
    # the law on the navigation filter's (USBL + DVL) estimate, in flight from astern: the yaw
    # departure of docs/control.md history 23 (5.96 and 0.94 m here before history 24)
    ("station_keeping_usbl_dvl", 3, ("current.mean=[-0.5,0.0,0.0]",)),
    ("station_keeping_usbl_dvl", 13, ("current.mean=[-0.5,0.0,0.0]",)),   # held out
])
def test_station_keeping_holds_the_point_in_the_current(name, seed, overrides):
    r = _run(name, seed, overrides)
    m, ctrl = r.metrics, r.scenario["controller"]
    assert m["diverged"] is None
    # regression bound: campaigns 0.24-0.29 m (0.2 and 0.5 m/s, every bearing), worst seed 0.43;
    # the 0.25 m with every run settled within 120 s is not met (README)
    assert m["rms_position_error_second_half_m"] < 0.5, m
    assert m["max_position_error_m"] is None or m["max_position_error_m"] < 3.0, m
    if ctrl["kind"] == "probability_gain":                          # the duty cycle tracks P
        assert abs(m["duty_cycle"] - ctrl["P"]) < 0.02


def test_station_keeping_at_0_35_m_s_meets_the_target_on_a_mean_of_four_seeds():
    """0.35 m/s from ahead, between the blend and u*, on the first two seeds of each set
    (1, 2 of the campaigns; 11, 12 held out): the issue's 0.25 m, on the campaigns' metric
    (rms after settling for a run settled by half-time, over the second half otherwise), as a
    mean since the row is chaotic per seed. Before the yaw loop followed the flow in flight
    (docs/control.md history 39) 0.268 m (0.355, 0.204, 0.290, 0.222); with it 0.222 (every
    seed settled by half-time). Left to drift the hull is carried 105 m."""
    errs = []
    for seed in (1, 2, 11, 12):
        m = _run("station_keeping", seed, (current(0.35, "ahead"),)).metrics
        assert m["diverged"] is None
        errs.append(station_error(m))
    assert np.mean(errs) < 0.25, errs


@pytest.mark.parametrize("seeds", [(1, 2, 3, 4), (11, 12, 13, 14)])  # shipped, held out
def test_station_keeping_in_still_water_holds_the_point(seeds):
    """The hull lay in a phantom current along itself until history 26 (second half 1.42 and
    0.92 m on seeds 3 and 13 then; 0.40 and 0.19 after). Still water is chaotic per seed: the
    crab told as asked in flight (history 36) acts on 8 of seed 3's 6000 control periods and
    moves its second half from 0.46 to 0.56 m, so the bound is on a mean of four seeds (0.45
    and 0.37 before history 36, 0.44 and 0.39 after). Left to drift, the hull wanders 3-5 m."""
    errs = []
    for seed in seeds:
        m = _run("station_keeping", seed, ("current.mean=[0.0,0.0,0.0]",)).metrics
        assert m["diverged"] is None
        assert m["max_position_error_m"] is None or m["max_position_error_m"] < 3.0, m
        errs.append(m["rms_position_error_second_half_m"])
    assert np.mean(errs) < 0.5, errs


@pytest.mark.parametrize("seed", [5, 14])                          # seeds 1-8, held out
def test_in_flight_the_observer_is_told_across_the_current_what_the_law_asked(seed):
    """Holding station in flight the observer is told across the hull the lateral force the law
    asked of the crab (docs/control.md history 36), so across the current the loop's
    equilibrium l1 = mean(a_t - a_cmd) / (P k1) (history 35, tools/loop_equilibrium.py) is nil:
    at 0.5 m/s from ahead 0.001 m on both seeds, measured offsets -0.004 and +0.022 m. Told the
    tail's cross force as delivered (the crab's lift left to d^) it was 0.028 and 0.047 m,
    measured 0.045 and 0.083 (0.02-0.07 on seeds 3-6 and 11-14); 0.05 m is the tool's accuracy
    at 0.5 m/s. A vehicle left to drift leaves the point at once."""
    q = loop_equilibrium._one(("0.5:ahead", seed))
    assert q["rms_second_half"] < 0.5, q
    # (along the mean current, across it, vertical)
    assert abs(q["predicted"][1]) < 0.015, q
    assert abs(q["measured"][1]) < 0.015 + 0.05, q


@pytest.mark.parametrize("seed", [7, 18])                          # seeds 1-8, held out
def test_in_full_flight_the_observer_is_told_vertically_what_the_law_asked(seed):
    """Holding station on the held pitch's whole map the observer is told vertically the force
    the law asked, within what a held pitch makes there (docs/control.md history 37), so the
    loop's vertical equilibrium is nil but for the blend's told-as-delivered share: at 0.35 m/s
    from ahead +0.050 and +0.049 m, measured +0.054 and +0.063. Told the held pitch's lift as
    delivered it was +0.23 and +0.285 m, measured +0.23 and +0.29 (-0.23 to +0.29 over seeds
    1-8 and 11-18), which these bounds reject; 0.05 m is the tool's accuracy. A vehicle left
    to drift leaves the point at once."""
    q = loop_equilibrium._one(("0.35:ahead", seed))
    assert q["rms_second_half"] < 0.5, q
    assert abs(q["predicted"][2]) < 0.1, q
    assert abs(q["measured"][2]) < 0.1 + 0.05, q


def test_depth_change_follows_the_reference_down():
    r = _run("depth_change")
    m = r.metrics
    assert m["diverged"] is None
    z = r.column("z")
    assert abs(z[-1] - 15.0) < 0.5                                   # at the new depth
    # (measured 0.31 m on the shipped seed; seeds 1-8: 0.18-0.43 m where settled, 6 of 8; was
    # 0.23 m before the lagged flow estimate, which costs the descent and wins the rest: README)
    assert m["settled"] and m["rms_position_error_m"] < 0.45, m
    # ... and on the way down: at t = 60 s the reference is at 11 m; the hovering tail trails it
    # (measured 7.8 m on the shipped seed: the 0.1 m/s descent is not followed, README)
    assert z[len(z) // 4] > 7.0


@pytest.mark.parametrize("seed", [None, 12])                       # shipped, held out
def test_waypoints_are_followed_with_way_on(seed):
    r = _run("waypoints", seed)
    m = r.metrics
    assert m["diverged"] is None
    # the 0.3 m: campaign 0.24-0.29 m (seeds 1-8, mean 0.255), held out 11-18
    # 0.24-0.31 m (0.262). Before the flow estimate took the hull's own turn out of d^ and read
    # it with the observer's lag (docs/control.md history 19) this seed gave 0.308 and seed 12
    # 0.304 m, which this bound rejects. The rounded corners alone are 0.15 m
    assert m["rms_cross_track_error_m"] < 0.3, m
    assert np.abs(r.column("theta")).max() < 0.8                    # no porpoising (0.72)
    # the reference was followed round: the vehicle ends near the last leg
    assert np.linalg.norm(r.log[-1, 1:3] - np.array([0.0, 40.0])) < 30.0


@pytest.mark.parametrize("seed", [None, 11])                       # shipped, held out
def test_depth_change_in_transit_follows_the_glide_path(seed):
    r = _run("depth_change_transit", seed)
    m = r.metrics
    assert m["diverged"] is None
    # the 0.3 m (seeds 1-8: 0.11-0.15 m, held out 11-18: 0.13 m mean); a vehicle that
    # coasts on at 5 m ends 10 m off the path
    assert m["rms_cross_track_error_m"] < 0.3, m
    z = r.column("z")
    assert abs(z[len(z) * 3 // 4] - 15.0) < 0.5                    # at the new depth at t = 90 s


def test_station_keeping_on_1_hz_fixes_with_the_observer_matched_to_them():
    # held-out seed (campaign: seeds 1-8, 0.26 m, worst 0.31, after the observer was matched to
    # the fix noise; 0.32 m and 3x the thrust energy before): the 0.4 m
    r = _run("station_keeping", 12, ("sensors.position.rate=1.0", "sensors.position.noise=0.15"))
    m = r.metrics
    assert m["diverged"] is None
    assert m["settled"] and m["rms_position_error_m"] < 0.4, m


def _in_flight(seed, overrides=(), U=0.5):
    """Station keeping in a current of U m/s from ahead: (metrics, depth error rms over the
    second half, m)."""
    r = _run("station_keeping", seed, (f"current.mean=[{U},0.0,0.0]", *overrides))
    assert r.metrics["diverged"] is None
    t = r.column("t")
    ez = (r.column("z") - r.column("z_ref"))[t >= t[-1] / 2]
    return r.metrics, float(np.sqrt(np.mean(ez ** 2)))


@pytest.mark.parametrize("seed", [7, 15])                          # seeds 1-8, held out
def test_depth_is_held_in_flight_with_the_pitch_integral(seed):
    """At 0.5 m/s the pitch makes the vertical force (flight), and the tail delivers the pitch
    moment only part of the time: on PD alone the hull held a pitch short of its target and the
    depth wandered (second half 0.169 and 0.195 m rms on these seeds; 0.05-0.20 on seeds 1-8
    and 11-18, 0.104 mean). With the pitch integral of docs/control.md history 27: 0.094 and
    0.107 m (0.03-0.11, mean 0.062, lower on each of the 16 seeds); with the lift of the held
    pitch told to the observer (history 32) 0.078 and 0.074; with the pitch on the held pitch's
    whole map (history 34) 0.092 and 0.086. A vehicle left to drift leaves the point at once."""
    m, depth = _in_flight(seed)
    assert depth < 0.13
    assert m["rms_position_error_second_half_m"] < 0.5, m


@pytest.mark.parametrize("seed, trim", [(4, -1.0), (13, 1.0)])     # seeds 1-8, held out
def test_a_trim_error_in_flight_is_held_without_a_depth_offset(seed, trim):
    """The plant 1 N heavy (or light: B - W, 0.3 % of the weight) and the controller's model
    neutral, at 0.5 m/s: in flight a pitch holds that force, and the observer is told the lift
    of that pitch (docs/control.md history 32). Left to d^, the law's -M d^ undid the lift and
    the depth settled off by it over the law's stiffness: 0.484 and 0.393 m rms over the
    second half on these seeds; told, 0.119 and 0.133 (0.149 and 0.157 on the held pitch's
    whole map, history 34). A vehicle left to drift sinks or rises at once."""
    m, depth = _in_flight(seed, (f"vehicle.params.B_minus_W={trim}",))
    assert depth < 0.2
    assert m["rms_position_error_second_half_m"] < 0.35, m


@pytest.mark.parametrize("seed", [4, 16])                          # seeds 1-8, held out
def test_a_trim_error_below_u_star_is_held_by_the_pitch(seed):
    """The plant 1 N heavy at 0.35 m/s (above the hover/flight blend, below u*): there the
    linear flight gain is negative, the guidance asked no pitch and the hull sank (second-half
    depth error 1.03 and 1.10 m rms on these seeds). Holding station on the current filter the
    pitch is the held pitch's whole map at the larger of the low-passed flow speed and |c^|
    (docs/control.md history 34): 0.355 and 0.295 m. A vehicle left to drift sinks at once."""
    m, depth = _in_flight(seed, ("vehicle.params.B_minus_W=-1.0",), U=0.35)
    assert depth < 0.6
    assert m["rms_position_error_second_half_m"] < 0.7, m


@pytest.mark.parametrize("seed, overrides", [
    (7, ("current.mean=[0.0,0.0,0.0]",)),                           # seeds 1-8
    (16, ("current.mean=[0.0,0.0,0.0]",)),                          # held out
    (17, ("current.mean=[0.35,0.0,0.0]",)),                         # held out, near u*
])
def test_on_the_realistic_sensors_the_current_comes_from_the_dvl(seed, overrides):
    """On the USBL + DVL suite the current filter runs on the DVL's velocity over ground
    (docs/control.md history 29); before, the guidance had only the force inversion's current,
    a phantom of 0.2-0.3 m/s in still water, and the u* blend on its flow speed. Second half
    before: still water 0.447 and 1.053 m, 0.35 m/s 0.526 m; after, with the attitude held
    while navigation acquires (history 30), 0.248, 0.341 and 0.254 m (campaign: still water
    0.34 -> 0.28 [0.54 -> 0.26], 0.35 m/s 0.35-0.41 -> 0.32-0.35 [0.50-0.58 -> 0.33-0.47] m).
    The bound 0.4 m; a vehicle left to drift wanders metres."""
    r = _run("station_keeping_usbl_dvl", seed, overrides)
    m = r.metrics
    assert m["diverged"] is None
    assert m["rms_position_error_second_half_m"] < 0.4, m
