"""Closed-loop regression on the shipped scenarios at full length: what issue 4 asks of the
controller on the vehicle. Each run is the one `auv-mj run` makes (the one runner); the bounds
are the issue's targets, not fitted to today's numbers (measured values in the comments)."""

import numpy as np
import pytest

from auv_mj import runner, scenario


def _run(name, seed=None, overrides=()):
    sc = scenario.load(name, overrides=list(overrides), seed=seed)
    sc["output"]["recording"] = sc["output"]["figures"] = False
    return runner.run(sc)


@pytest.mark.parametrize("name, seed, overrides", [
    ("station_keeping", None, ()),                                  # shipped seed: 0.173 m
    ("station_keeping", 5, ()),                                     # 0.134 m
    ("station_keeping_continuous", None, ()),                       # 0.14 m
    ("station_keeping_pid", None, ()),                              # 0.16 m
    ("station_keeping", 9, ("current.mean=[0.15,0.05,0.0]",)),      # a current not in the repo
])
def test_station_keeping_holds_the_point_in_the_current(name, seed, overrides):
    r = _run(name, seed, overrides)
    m, ctrl = r.metrics, r.scenario["controller"]
    assert m["diverged"] is None
    assert m["settled"] and m["rms_position_error_m"] < 0.3, m     # issue 4: below 0.3 m
    if ctrl["kind"] == "probability_gain":                          # the duty cycle tracks P
        assert abs(m["duty_cycle"] - ctrl["P"]) < 0.02              # 0.80 against 0.8


def test_depth_change_settles_at_the_new_depth():
    m = _run("depth_change").metrics                                # 0.19 m after 203 s
    assert m["settled"] and m["rms_position_error_m"] < 0.3, m


def test_waypoints_are_followed_with_way_on():
    r = _run("waypoints")
    err = np.linalg.norm(r.log[:, [runner.COL[a] for a in "xyz"]]
                         - r.log[:, [runner.COL[a + "_ref"] for a in "xyz"]], axis=1)
    # whole-run rms 0.35 m on the shipped seed; it was ~9 m when the hull porpoised
    assert np.sqrt(np.mean(err ** 2)) < 1.0
    theta = r.log[:, runner.COL["theta"]]
    assert np.abs(theta).max() < 0.4                                # no porpoising (+-45 deg then)
