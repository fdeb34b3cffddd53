"""The scenario runner and `auv-mj run / list / compare`: outputs, validation, divergence,
determinism, and the recording read back with rerun's own reader."""

import json

import numpy as np
import pytest

from auv_mj import cli, rrd, runner, scenario
from auv_mj.schema import ConfigError

SHORT = ["duration=4.0"]


def run_cli(args, capsys):
    code = cli.main(args)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("path", scenario.shipped(), ids=lambda p: p.stem)
def test_every_shipped_scenario_validates(path):
    sc = scenario.load(path)
    assert sc["name"] == path.stem and sc["description"]


def test_default_run_writes_every_output(tmp_path, capsys):
    out = tmp_path / "sk"
    code, stdout, _ = run_cli(["run", "--out", str(out), "--set", "duration=4.0"], capsys)
    assert code == 0, stdout
    for name in ("scenario.toml", "trajectory.csv", "metrics.json", "recording.rrd",
                 "figures/position_error.png", "figures/estimates.png", "figures/thrust_and_duty.png"):
        assert (out / name).is_file(), name
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ("t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                "x_hat", "y_hat", "z_hat", "vx_hat", "vy_hat", "vz_hat", "x_ref", "y_ref", "z_ref",
                "thrust", "gimbal_yaw", "gimbal_pitch", "rudder_upper", "rudder_lower",
                "plane_port", "plane_starboard", "xi", "cx", "cy", "cz"):
        assert col in header, col
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("rms_position_error_m", "max_position_error_m", "settling_time_s", "thrust_impulse_Ns",
                "thrust_energy", "thruster_on_time_s", "duty_cycle", "saturation_fraction",
                "peak_thrust_N", "wall_time_s", "realtime_factor"):
        assert key in metrics, key
    # the resolved scenario runs again as it is and says which scenario it was
    resolved = scenario.load(out / "scenario.toml")
    assert resolved["name"] == "station_keeping" and resolved["duration"] == 4.0


def test_recording_reads_back_one_row_per_logged_step(tmp_path):
    sc = scenario.load("station_keeping", SHORT)
    result = runner.run(sc)
    from auv_mj import recording
    path = tmp_path / "r.rrd"
    recording.write(path, result)
    rec = rrd.read(path)
    n = len(result.log)
    assert n == int(4.0 * sc["output"]["log_rate"]) + 1
    for entity in ("world/vehicle", "world/estimate", "world/vehicle/thrust", "state/thrust",
                   "state/x", "state/x_hat", "state/vz_hat", "state/xi", "state/meas_psi"):
        assert rec.rows[entity] == n, entity
    t, thrust = rec.series["state/thrust"]
    np.testing.assert_allclose(t, result.column("t"), atol=1e-9)
    np.testing.assert_array_equal(thrust, result.column("thrust"))
    assert "[controller]" in rec.static["meta/scenario"] and "<mujoco" in rec.static["meta/model"]
    assert rec.versions["seed"] == sc["seed"]


def test_same_seed_same_run_bit_for_bit_and_other_seed_differs():
    a = runner.run(scenario.load("station_keeping", SHORT))
    b = runner.run(scenario.load("station_keeping", SHORT))
    c = runner.run(scenario.load("station_keeping", SHORT, seed=99))
    assert np.array_equal(a.log, b.log, equal_nan=True)
    assert not np.array_equal(a.log, c.log, equal_nan=True)


def test_controllers_on_the_same_seed_see_the_same_current():
    a = runner.run(scenario.load("station_keeping", SHORT))
    b = runner.run(scenario.load("station_keeping_pid", SHORT))
    for col in ("cx", "cy", "cz"):
        assert np.array_equal(a.column(col), b.column(col))
    assert not np.array_equal(a.column("thrust_cmd"), b.column("thrust_cmd"))


@pytest.mark.parametrize("content, key, reason", [
    ('duration = 10.0\n[bogus]\nx = 1\n', "bogus", "unknown key"),
    ('duration = "long"\n', "duration", "expected a number"),
    ('duration = -5.0\n', "duration", ">= "),
    ('[current]\nmean = [0.1, 0.2]\n', "current.mean", "expected 3 numbers"),
    ('[controller]\nkind = "lqr"\n', "controller.kind", "must be one of"),
    ('[vehicle.params]\nnot_a_param = 1.0\n', "vehicle.params.not_a_param", "unknown parameter"),
    ('[sensors.depth]\ndropout = 1.5\n', "sensors.depth.dropout", "<= 1"),
    ('duration = \n', "", "not valid TOML"),
])
def test_bad_scenario_files_exit_2_naming_file_key_and_reason(tmp_path, capsys, content, key, reason):
    bad = tmp_path / "bad.toml"
    bad.write_text(content)
    code, _, err = run_cli(["run", str(bad), "--out", str(tmp_path / "o"), "--quiet"], capsys)
    assert code == 2
    assert str(bad) in err and reason in err and (f"'{key}'" in err if key else True)
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_bad_override_names_the_override(capsys, tmp_path):
    code, _, err = run_cli(["run", "--set", "duration=-1.0", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--set duration=-1.0" in err and "'duration'" in err
    code, _, err = run_cli(["run", "--set", "controller.P=2.0", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "controller" in err and "2.0" in err and "Traceback" not in err
    code, _, err = run_cli(["run", "--set", "nope.key=1", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "'nope'" in err


def test_diverging_run_exits_3_and_keeps_its_partial_outputs(tmp_path, capsys):
    out = tmp_path / "div"
    code, _, err = run_cli(["run", "open_loop", "--out", str(out), "--quiet",
                            "--set", "open_loop.body_wrench=[100, 0, 0, 0, 0, 0]",
                            "--set", "output.max_speed=3.0"], capsys)
    assert code == 3 and "speed above" in err and "Traceback" not in err
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert 10 < len(rows) < 30 * 50 + 1                  # stopped early, rows kept
    assert np.all(np.isfinite(rows[:, 1:13]))
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["diverged"].startswith("speed above")
    assert rrd.read(out / "recording.rrd").rows["world/vehicle"] == len(rows)


def test_running_the_paper_example_points_to_auv_mj_paper(capsys, tmp_path):
    code, _, err = run_cli(["run", "paper_example", "--out", str(tmp_path / "x"), "--quiet"], capsys)
    assert code == 2 and "auv-mj paper --scenario" in err and "Traceback" not in err


def test_list_and_compare(tmp_path, capsys):
    code, out, _ = run_cli(["list"], capsys)
    assert code == 0 and "station_keeping" in out and "waypoints" in out
    dirs = []
    for name in ("station_keeping", "station_keeping_pid"):
        d = tmp_path / name
        assert cli.main(["run", name, "--out", str(d), "--quiet", "--set", "duration=2.0",
                         "--set", "output.recording=false", "--set", "output.figures=false"]) == 0
        dirs.append(str(d))
    md = tmp_path / "compare.md"
    code, out, _ = run_cli(["compare", *dirs, "--out", str(md)], capsys)
    assert code == 0 and "probability_gain" in out and "pid" in out
    assert "| thrust_energy |" in md.read_text()
    code, _, err = run_cli(["compare", str(tmp_path)], capsys)
    assert code == 2 and "no metrics.json" in err


def test_run_summary_names_the_error_it_reports(tmp_path, capsys):
    """The summary line says which error it gives: a path's cross-track error, or the rms after
    settling, or, for a run that never settled, over the run (never "after settling at n/a")."""
    quiet = ["--set", "output.recording=false", "--set", "output.figures=false"]
    code, out, _ = run_cli(["run", "waypoints", "--out", str(tmp_path / "w"), "--set", "duration=4.0",
                            *quiet], capsys)
    assert code == 0 and "cross-track error" in out and "while the reference moves" in out
    m = json.loads((tmp_path / "w" / "metrics.json").read_text())
    assert f"{m['rms_cross_track_error_m']:.3g} m rms" in out
    # 1 s of station keeping from 2 m off: not settled
    code, out, _ = run_cli(["run", "station_keeping", "--out", str(tmp_path / "s"), "--set",
                            "duration=1.0", "--set", "initial.eta=[2.0,0.0,10.0,0.0,0.0,3.14159]",
                            *quiet], capsys)
    assert code == 0 and "not settled" in out and "n/a" not in out
    # a polyline at speed 0 is station keeping (at its last point; reference.Path): no
    # cross-track error in the metrics either (the summary line and the campaign table agree)
    code, out, _ = run_cli(["run", "waypoints", "--out", str(tmp_path / "z"), "--set", "duration=1.0",
                            "--set", "reference.speed=0.0", *quiet], capsys)
    m = json.loads((tmp_path / "z" / "metrics.json").read_text())
    assert code == 0 and "cross-track" not in out and m["rms_cross_track_error_m"] is None


def test_scenarios_readme_documents_every_key():
    assert scenario.readme_table() in scenario.README.read_text()


def test_overrides_are_validated_like_the_file():
    with pytest.raises(ConfigError, match="controller.rate"):
        scenario.load("station_keeping", ["controller.rate=1000.0", "dt=0.002"])


def test_mujoco_bad_acceleration_warning_stops_the_run():
    """MuJoCo's bad-acceleration counter (read through a live view of data.warning) ends the run
    at the next log row, with what was logged kept."""
    import mujoco
    from auv_mj.runner import Simulation, open_loop_command
    sc = scenario.resolve({"duration": 1.0, "controller": {"kind": "none"}})
    sim = Simulation(sc)
    cmd = open_loop_command(sc)
    while sim.k < 100:
        sim.observe()
        sim.step(cmd, sim.next_event - sim.k)
    assert sim.diverged is None
    sim.phys.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number = 1
    while not sim.finished:
        sim.observe()
        if not sim.finished:
            sim.step(cmd, sim.next_event - sim.k)
    assert "bad acceleration" in sim.diverged and 100 <= sim.k < 120


@pytest.mark.parametrize("current", ["gauss_markov", "constant"])
def test_c_stepping_loop_is_the_python_loop_bit_for_bit(monkeypatch, current):
    """Simulation.step's C loop (plugin/stepper.c) against its Python loop, over several current
    blocks, with the gimbal slewing and the thrust gated: every logged value and the thrust
    integrals identical."""
    sc = scenario.load("station_keeping", ["duration=5.0", f"current.kind={current!r}"])
    sc["output"]["recording"] = sc["output"]["figures"] = False
    c = runner.run(sc)
    monkeypatch.setattr(runner.Simulation, "step", runner.Simulation._step_python)
    py = runner.run(sc)
    assert c.log.shape == py.log.shape and np.array_equal(c.log, py.log, equal_nan=True)
    for key in ("thrust_impulse_Ns", "thrust_energy", "thruster_on_time_s"):
        assert c.metrics[key] == py.metrics[key], key
    gimbal = py.column("gimbal_yaw")
    assert np.count_nonzero(np.diff(gimbal)) > 10        # the slew was exercised


def test_mujoco_error_in_the_c_stepping_loop_raises_as_mj_step_does():
    """An mju_error inside the C loop comes back as mujoco.FatalError (the process survives),
    with the message the bindings give, after the steps done before it."""
    import mujoco
    from auv_mj.control.allocation import ActuatorCommand
    sc = scenario.load("station_keeping", ["duration=1.0"])
    sim = runner.Simulation(sc)
    sim.step(ActuatorCommand(), 3)
    m, d = sim.phys.model, sim.phys.data
    m.opt.integrator = 99                                  # mj_step: mju_error
    with pytest.raises(mujoco.FatalError) as direct:
        mujoco.mj_step(m, d)
    with pytest.raises(mujoco.FatalError) as looped:
        sim.step(ActuatorCommand(), 5)
    assert str(looped.value) == str(direct.value) and "integrator" in str(looped.value)
    assert sim.k == 3
