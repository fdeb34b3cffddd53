"""Standard manoeuvres: each ITTC definition on a synthetic trajectory whose answer is known by
construction, the vehicle against invariants (mirror symmetry, speed independence of the
diameter for a model whose forces are all quadratic in the velocity), and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import auv_mj
from auv_mj.cli import main
from auv_mj.maneuvers import ittc
from auv_mj.maneuvers import procedures as P
from reference.fossen import load_params as table_params  # tests/reference: no auv_mj import

# --- definitions on synthetic trajectories -----------------------------------------------------


def _circle_track(R, U0, u_turn, v_turn, psi0_deg=0.0, sense=1.0, t_ex=5.0, turns=2.5):
    """A straight approach at U0 along heading psi0, then (at t_ex) a circle of radius R
    entered tangentially at the execute point, flown at constant (u, v)."""
    psi0 = math.radians(psi0_deg)
    dt = 0.01
    t1 = np.arange(0.0, t_ex, dt)
    Ut = math.hypot(u_turn, v_turn)
    w = Ut / R
    t2 = np.arange(0.0, turns * 2 * math.pi / w, dt)
    th = w * t2
    along = np.concatenate([U0 * (t1 - t_ex), R * np.sin(th)])
    across = np.concatenate([0 * t1, R * (1 - np.cos(th))]) * sense
    x = along * math.cos(psi0) - across * math.sin(psi0)
    y = along * math.sin(psi0) + across * math.cos(psi0)
    psi = psi0 + np.concatenate([0 * t1, sense * th])
    u = np.concatenate([np.full_like(t1, U0), np.full_like(t2, u_turn)])
    v = np.concatenate([0 * t1, np.full_like(t2, v_turn * sense)])
    t = np.concatenate([t1, t_ex + t2])
    return t, x, y, np.angle(np.exp(1j * psi)), u, v, t_ex


@pytest.mark.parametrize("psi0_deg,sense", [(0.0, 1.0), (37.0, 1.0), (-120.0, -1.0)])
def test_turning_circle_definitions_on_a_known_circle(psi0_deg, sense):
    R, U0, u, v = 4.0, 1.5, 0.9, -0.3
    t, x, y, psi, uu, vv, t_ex = _circle_track(R, U0, u, v, psi0_deg, sense)
    r = ittc.turning_circle(t, x, y, psi, uu, vv, t_ex)
    assert r.advance_m == pytest.approx(R, abs=2e-3)          # entered tangentially: R at 90 deg
    assert r.transfer_m == pytest.approx(R, abs=2e-3)
    assert r.tactical_diameter_m == pytest.approx(2 * R, abs=2e-3)
    assert r.steady_turning_diameter_m == pytest.approx(2 * R, rel=1e-6)
    assert r.speed_loss_fraction == pytest.approx(1 - math.hypot(u, v) / U0, rel=1e-9)
    assert r.drift_angle_deg == pytest.approx(math.degrees(math.atan2(abs(v), u)), rel=1e-9)


def test_turning_circle_reports_none_for_what_the_run_did_not_reach():
    t, x, y, psi, u, v, t_ex = _circle_track(4.0, 1.5, 1.0, 0.0, turns=0.4)   # 144 deg only
    r = ittc.turning_circle(t, x, y, psi, u, v, t_ex)
    assert r.advance_m == pytest.approx(4.0, abs=2e-3)
    assert r.tactical_diameter_m is None and r.steady_turning_diameter_m is None


def test_circle_fit_recovers_a_noisy_circle():
    rng = np.random.default_rng(3)
    th = np.linspace(0, 2 * math.pi, 400)
    x = 3.0 + 7.5 * np.cos(th) + rng.normal(0, 0.01, th.size)
    y = -2.0 + 7.5 * np.sin(th) + rng.normal(0, 0.01, th.size)
    xc, yc, R = ittc.fit_circle(x, y)
    assert (xc, yc, R) == pytest.approx((3.0, -2.0, 7.5), abs=5e-3)


def _zigzag_sine(A_deg, b_deg, period, t_ex=2.0):
    """Heading A sin(w (t - t_ex)) after t_ex; the rudder command reverses whenever the heading
    reaches +-b (as the procedure does): the overshoots are A - b by construction."""
    w = 2 * math.pi / period
    t = np.arange(0.0, t_ex + 3 * period, 0.001)
    psi = np.where(t >= t_ex, A_deg * np.sin(w * (t - t_ex)), 0.0)
    rud = np.zeros_like(t)
    cmd = 1.0
    for k, tk in enumerate(t):
        if tk >= t_ex:
            if cmd > 0 and psi[k] >= b_deg or cmd < 0 and psi[k] <= -b_deg:
                cmd = -cmd
            rud[k] = cmd
    return t, np.radians(psi), rud, t_ex, w


def test_zigzag_overshoots_and_times_of_a_heading_sine():
    A, b, T = 17.0, 10.0, 40.0
    t, psi, rud, t_ex, w = _zigzag_sine(A, b, T)
    z = ittc.zigzag(t, psi, rud, t_ex, b)
    assert z.first_overshoot_deg == pytest.approx(A - b, abs=1e-3)
    assert z.second_overshoot_deg == pytest.approx(A - b, abs=1e-3)
    t_check = (math.pi / 2 - math.asin(b / A)) / w          # from reaching b to the peak
    assert z.first_overshoot_time_s == pytest.approx(t_check, abs=2e-3)
    assert z.second_overshoot_time_s == pytest.approx(t_check, abs=2e-3)
    assert z.initial_turning_time_s == pytest.approx(math.asin(b / A) / w, abs=2e-3)
    assert z.period_s == pytest.approx(T, abs=2e-3)


def test_zigzag_whose_heading_never_checks_has_no_overshoot():
    t = np.arange(0.0, 30.0, 0.01)
    psi = np.radians(np.where(t > 1, 5.0 * (t - 1), 0.0))            # turns on for ever
    rud = np.where(t >= 1, np.where(psi >= math.radians(10), -1.0, 1.0), 0.0)
    z = ittc.zigzag(t, psi, rud, 1.0, 10.0)
    assert z.first_overshoot_deg is None and z.second_overshoot_deg is None


def test_residual_yaw_rate_of_a_decay_to_a_known_rate():
    t = np.arange(0.0, 60.0, 0.05)
    r_res, r0, T = math.radians(2.5), math.radians(12.0), 3.0
    r = r_res + (r0 - r_res) * np.exp(-t / T)
    assert ittc.residual_yaw_rate(t, r, 50.0) == pytest.approx(2.5, abs=1e-5)
    assert ittc.residual_yaw_rate(t, r0 * np.exp(-t / T), 50.0) == pytest.approx(0.0, abs=1e-5)


def test_spiral_loop_width_of_constructed_branches():
    d_down = np.linspace(15, -15, 31)
    d_up = d_down[::-1]
    r_down = 20 * np.tanh((d_down + 6.0) / 2)             # changes sign at -6 deg going down
    r_up = 20 * np.tanh((d_up - 6.0) / 2)                 # and at +6 deg going up
    assert ittc.spiral_loop_width(d_down, r_down, d_up, r_up) == pytest.approx(12.0, abs=1e-2)
    r_stable = 2.0 * d_down
    assert ittc.spiral_loop_width(d_down, r_stable, d_up, 2.0 * d_up) == pytest.approx(0.0, abs=1e-12)
    # a branch that never changes sign: the loop is wider than the sweep (lower bound = range)
    assert ittc.spiral_loop_width(d_down, np.full(31, 5.0), d_up, r_up) == pytest.approx(30.0)


def test_step_response_of_first_and_second_order_systems():
    t = np.arange(0.0, 80.0, 0.001)
    tau, z0, z1, ts = 3.0, 10.0, 12.0, 5.0
    s = np.clip(t - ts, 0, None)
    z = z0 + (z1 - z0) * (1 - np.exp(-s / tau))
    st = ittc.step_response(t, z, ts, z0, z1)
    assert st.rise_time_s == pytest.approx(tau * math.log(9.0), abs=2e-3)
    assert st.overshoot_m == 0.0
    assert st.settling_time_s == pytest.approx(tau * math.log(20.0), abs=2e-3)
    zeta, wn = 0.3, 0.8
    wd = wn * math.sqrt(1 - zeta ** 2)
    y = 1 - np.exp(-zeta * wn * s) * (np.cos(wd * s) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * s))
    st = ittc.step_response(t, z0 + (z1 - z0) * y, ts, z0, z1)
    assert st.overshoot_m == pytest.approx(2.0 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)),
                                           rel=1e-4)
    # a step downwards (shallower) is measured the same way
    st = ittc.step_response(t, z0 - (z1 - z0) * y, ts, z0, z0 - 2.0)
    assert st.overshoot_m == pytest.approx(2.0 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)),
                                           rel=1e-4)


# --- the vehicle ------------------------------------------------------------------------------

FAST = dict(turn_deg=560.0, approach_s=2.0)


def test_port_and_starboard_turns_mirror_each_other():
    veh = auv_mj.Vehicle()
    s = P.Settings(turn_deg=200.0, approach_s=2.0)
    a = P.turning_circle(veh, 1.5, 10.0, s)
    b = P.turning_circle(veh, 1.5, -10.0, s)
    for k in ("advance_m", "transfer_m", "tactical_diameter_m"):
        assert a.results[k] == pytest.approx(b.results[k], rel=1e-9, abs=1e-12), k
    ra, rb = a.runs["turn"], b.runs["turn"]
    n = min(len(ra.t), len(rb.t))
    np.testing.assert_allclose(ra.eta[:n, 1], -rb.eta[:n, 1], atol=1e-9)     # y mirrored
    np.testing.assert_allclose(ra.eta[:n, 0], rb.eta[:n, 0], atol=1e-9)
    np.testing.assert_allclose(ra.psi[:n], -rb.psi[:n], atol=1e-9)
    assert a.results["tactical_diameter_m"] > 0.5


def test_turning_diameter_does_not_depend_on_speed_when_every_force_is_quadratic():
    """With the CG on the CB (zg = 0) the horizontal turn has no speed-independent force left:
    added mass, lift, fins, cross-flow and axial drag all scale as U^2, as does the trim thrust,
    so scaling the speed scales time and leaves the path (a linear model's property, kept by a
    quadratic one). A linear damping term (N_r, N m s) does not scale, and moves the diameter."""
    s = P.Settings(**FAST)
    flat = auv_mj.Vehicle(params={"zg": 0.0})
    d = [P.turning_circle(flat, U, 13.6, s).results["steady_turning_diameter_m"] for U in (1.0, 2.0)]
    assert d[0] == pytest.approx(d[1], rel=2e-3)
    damped = auv_mj.Vehicle(params={"zg": 0.0, "N_r": -2.0})
    dz = [P.turning_circle(damped, U, 13.6, s).results["steady_turning_diameter_m"] for U in (1.0, 2.0)]
    assert abs(dz[0] - dz[1]) / dz[1] > 10 * abs(d[0] - d[1]) / d[1]


# the same hull with the Munk moments removed from the combined coefficients (what PythonVehicle-
# Simulator's remus100 does): straight-line stable, which the procedures must recognise
NO_MUNK = {"N_uv": 10.57, "M_uw": -10.57}


def test_pullout_tells_a_stable_vehicle_from_the_shipped_unstable_one():
    s = P.Settings(pullout_turn_deg=90.0, pullout_s=20.0, approach_s=2.0)
    stable = P.pullout(auv_mj.Vehicle(params=NO_MUNK), 1.5, 13.6, s)
    shipped = P.pullout(auv_mj.Vehicle(), 1.5, 13.6, s)
    assert stable.results["residual_yaw_rate_deg_s"] < 0.05
    assert shipped.results["residual_yaw_rate_deg_s"] > 5.0
    assert shipped.extra["starboard_residual_yaw_rate_deg_s"] == pytest.approx(
        -shipped.extra["port_residual_yaw_rate_deg_s"], rel=1e-9)


def _zigzag_sway_yaw(p, U, rudder_deg, switch_deg, executes=3, dt=1e-3, t_max=60.0):
    """First and second overshoot (deg; None: the yaw never checks) of a zig-zag of the 2-DOF
    sway-yaw model at constant surge U, written out from the table: (M_RB + M_A) [v', r'] =
    Prestero's combined U v, U r terms (C_RB's -m U r in Y) + Y_vv v|v| + Y_rr r|r| (N likewise)
    + the rudder's U^2 delta; rudder instant, RK4, the switching law of the ITTC definition."""
    m, xg = p["m"], p["xg"]
    Mi = np.linalg.inv([[m - p["Y_vdot"], m * xg - p["Y_rdot"]], [m * xg - p["N_vdot"], p["Izz"] - p["N_rdot"]]])

    def f(x, d):
        v, r = x[0], x[1]
        Y = (p["Y_uv"] * U * v + (p["Y_ur"] - m) * U * r + p["Y_vv"] * v * abs(v)
             + p["Y_rr"] * r * abs(r) + p["Y_uudr"] * U * U * d)
        N = (p["N_uv"] * U * v + (p["N_ur"] - m * xg) * U * r + p["N_vv"] * v * abs(v)
             + p["N_rr"] * r * abs(r) + p["N_uudr"] * U * U * d)
        return np.array([*(Mi @ [Y, N]), r])

    d, b = math.radians(rudder_deg), math.radians(switch_deg)
    sense = lambda d: math.copysign(1.0, p["N_uudr"] * d)        # the way the rudder turns it
    x, t, psi, flips = np.zeros(3), 0.0, [0.0], []
    while t < t_max and abs(x[2]) < math.pi:
        k1 = f(x, d); k2 = f(x + dt / 2 * k1, d); k3 = f(x + dt / 2 * k2, d); k4 = f(x + dt * k3, d)
        x, t = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + dt
        psi.append(math.degrees(x[2]))
        if len(flips) < executes and sense(d) * x[2] >= b:
            d = -d
            flips.append((len(psi) - 1, sense(d)))
        if len(flips) == executes and sense(d) * x[1] > 0 and t > 5.0 + dt * flips[-1][0]:
            break                                                 # the last one has checked
    psi, over = np.array(psi), []
    for j in range(2):
        if len(flips) <= j or (j + 1 == len(flips) and abs(psi[-1]) >= 180.0):
            over.append(None)                                     # turned on: never checked
            continue
        a, counter = flips[j]
        seg = -counter * psi[a:flips[j + 1][0] if j + 1 < len(flips) else len(psi)]
        over.append(float(seg.max() - switch_deg))
    return over


def test_zigzag_of_the_sea_trial_hull_is_the_sway_yaw_models():
    """The sea-trial damping checks the 10/10 zig-zag as the 2-DOF sway-yaw model of the same
    tables does (4.3 / 4.8 deg); the estimated damping never checks in either. 1.5 deg covers
    what the 2-DOF model leaves out: the fin servo's ~0.05 s lag (~0.5 deg at the 10 deg/s of
    the switch), roll, the surge loss and the depth hold."""
    assert _zigzag_sway_yaw(table_params(), 1.5, 10.0, 10.0)[0] is None
    expected = _zigzag_sway_yaw(table_params(damping="sea_trial"), 1.5, 10.0, 10.0)
    assert None not in expected and max(expected) < 10.0
    s = P.Settings(approach_s=2.0, zigzag_executes=3)
    zs = P.zigzag(auv_mj.Vehicle(damping="sea_trial"), 1.5, 10.0, 10.0, s)
    assert zs.extra["yaw_checked"]
    for k, e in zip(("first_overshoot_deg", "second_overshoot_deg"), expected):
        assert zs.results[k] == pytest.approx(e, abs=1.5), k


def test_zigzag_of_the_stable_hull_and_of_the_shipped_one():
    s = P.Settings(approach_s=2.0, zigzag_executes=3)
    z = P.zigzag(auv_mj.Vehicle(params=NO_MUNK), 1.5, 10.0, 10.0, s)
    assert z.extra["yaw_checked"]
    assert 0.0 < z.results["first_overshoot_deg"] < 10.0
    assert z.results["second_overshoot_deg"] > 0.0 and z.results["first_overshoot_time_s"] > 0.0
    zp = P.zigzag(auv_mj.Vehicle(params=NO_MUNK), 1.5, -10.0, 10.0, s)      # port first: mirror
    for k in ("first_overshoot_deg", "second_overshoot_deg", "first_overshoot_time_s"):
        assert zp.results[k] == pytest.approx(z.results[k], rel=1e-9), k
    zs = P.zigzag(auv_mj.Vehicle(), 1.5, 10.0, 10.0, s)
    assert not zs.extra["yaw_checked"] and zs.results["first_overshoot_deg"] is None


def test_spiral_loop_closes_for_the_stable_hull():
    s = P.Settings(spiral_steps=2, spiral_hold_s=15.0, spiral_window_s=4.0, approach_s=2.0,
                   reverse_spiral="off")
    o = P.spiral(auv_mj.Vehicle(params=NO_MUNK), 1.5, 10.0, s)
    assert o.results["loop_width_deg"] < 0.05
    r = np.array(o.extra["direct_yaw_rate_deg_s"])
    assert r[0] > 1.0 and r[len(r) // 2] < -1.0                # the sweep turned both ways


def test_speed_trial_measures_the_axial_drag_of_the_table():
    s = P.Settings(speed_levels=3, speed_hold_s=40.0, approach_s=2.0)
    o = P.speed_trial(auv_mj.Vehicle(), 1.5, s)
    assert o.extra["fitted_X_uu"] == pytest.approx(-1.62, rel=5e-3)
    assert o.results["speed_m_s"] == pytest.approx(1.5, rel=2e-3)
    o2 = P.speed_trial(auv_mj.Vehicle(params={"X_uu": -3.24}), 1.5, P.Settings(
        speed_levels=2, speed_hold_s=40.0, approach_s=2.0))
    assert o2.extra["fitted_X_uu"] == pytest.approx(-3.24, rel=5e-3)


def test_depth_step_reaches_the_new_depth():
    s = P.Settings(approach_s=2.0, depth_step_s=40.0)
    o = P.depth_step(auv_mj.Vehicle(), 1.5, s)
    rec = o.runs["step"]
    assert rec.eta[-1, 2] == pytest.approx(s.depth + s.depth_step_m, abs=0.05)
    assert 1.0 < o.results["rise_time_s"] < 30.0
    assert abs(rec.psi).max() < 1e-3                            # the heading hold kept it straight


# --- the command --------------------------------------------------------------------------------


@pytest.mark.parametrize("argv,needle", [
    (["turning_circle", "--angle", "20"], "fin limit"),
    (["zigzag", "--angle", "20/20"], "fin limit"),
    (["pullout", "--speed", "5"], "thrust_max"),
    (["speed_trial", "--speed", "-1"], "positive"),
    (["spiral", "--set", "nonsense=1"], "unknown key"),
    (["spiral", "--set", "params.N_xx=1"], "N_xx"),
    (["depth_step", "--angle", "5"], "does not apply"),
    (["zigzag", "--angle", "ten"], "RUDDER/HEADING"),
])
def test_bad_input_exits_2_with_the_reason(argv, needle, tmp_path, capsys):
    assert main(["maneuver", *argv, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()                        # nothing half-written


def test_an_unknown_damping_variant_exits_2_naming_the_option(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:          # argparse's own exit for a bad choice
        main(["maneuver", "depth_step", "--damping", "wet", "--out", str(tmp_path / "o")])
    assert exc.value.code == 2 and "--damping" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_command_writes_exactly_the_standard_keys(tmp_path):
    out = tmp_path / "ds"
    assert main(["maneuver", "depth_step", "--out", str(out), "--quiet", "--damping", "sea_trial",
                 "--set", "depth_step_s=20", "--set", "approach_s=1"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert list(res) == list(P.RESULT_KEYS)
    assert "sea-trial damping" in (out / "report.md").read_text()
    assert json.loads((out / "details.json").read_text())["settings"]["damping"] == "sea_trial"
    assert res["rise_time_s"] > 0 and res["advance_m"] is None
    assert (out / "report.md").exists() and (out / "figures" / "depth.png").exists()
