"""Replay of `auv-mj paper` recordings: self-contained, bit-identical, what-ifs, the golden run."""

import json
import tomllib

import numpy as np
import pytest
import rerun as rr

from auv_mj import cli, replay, rrd
from auv_mj.commands.replay import GOLDEN
from auv_mj.paper import recording
from auv_mj.paper.reproduce import CONTROLLERS
from test_replay import GOLDEN_TOL, run_cli     # one golden tolerance for every golden recording

GOLDEN_PAPER = GOLDEN / "paper_example.rrd"


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """A 0.5 s, two-path `auv-mj paper` run with the seed and noise scale given on the command line."""
    out = tmp_path_factory.mktemp("paper") / "out"
    assert cli.main(["paper", "--out", str(out), "--quiet", "--seed", "3", "--runs", "2",
                     "--noise-scale", "0.5", "--set", "simulation.duration=0.5"]) == 0
    return out


def test_a_paper_run_writes_a_self_contained_recording(paper_run):
    rec = rrd.read(paper_run / "recording.rrd")
    v = rec.versions
    assert (v["kind"], v["format"], v["seed"], v["runs"]) == ("paper", recording.FORMAT, 3, 2)
    sc = tomllib.loads(rec.static["meta/scenario"])
    assert (sc["simulation"]["seed"], sc["simulation"]["runs"], sc["plant"]["noise_scale"]) == (3, 2, 0.5)
    assert sc["simulation"]["duration"] == 0.5
    assert json.loads(rec.static["meta/gains"]) == json.loads((paper_run / "gains.json").read_text())
    assert len(json.loads(rec.static["meta/metrics"])["pid"]["iae"]) == 2
    # every column of every controller, at LOG_RATE (200 Hz) from the 1 kHz trajectory
    csv = np.loadtxt(paper_run / "trajectories" / "backstepping.csv", delimiter=",", skiprows=1)
    for ctrl in CONTROLLERS:
        for col in recording.SERIES:
            t, values = rec.series[f"paper/{ctrl}/{col}"]
            assert len(t) == 101 and t[-1] == pytest.approx(0.5)
    t, l1 = rec.series["paper/backstepping/l1"]
    np.testing.assert_allclose(t, csv[::5, 0], atol=1e-9)
    np.testing.assert_allclose(l1, csv[::5, 1], rtol=1e-9)


def test_a_fresh_paper_recording_replays_with_zero_deviation(paper_run, capsys):
    code, out, err = run_cli(["replay", str(paper_run / "recording.rrd")], capsys)
    assert code == 0, out + err
    assert "largest deviation 0 <=" in out
    report = replay.replay(paper_run / "recording.rrd")
    assert report.kind == "paper" and report.ok and report.max_abs_dev == 0.0
    names = {d.variable for d in report.deviations}
    assert {f"{c}/{col}" for c in CONTROLLERS for col in recording.SERIES} <= names
    assert "pid/iae[0]" in names or "pid/iae[1]" in names      # per-path metrics, both paths


def test_a_what_if_departs_and_out_holds_both_runs(paper_run, capsys, tmp_path):
    out_dir = tmp_path / "whatif"
    code, out, _ = run_cli(["replay", str(paper_run / "recording.rrd"), "--set", "plant.coefficient=0.11",
                            "--out", str(out_dir)], capsys)
    assert code == 1
    assert "DIVERGED" in out and "departs first" in out and "what-if replay with plant.coefficient=0.11" in out
    assert (out_dir / "metrics.json").is_file() and (out_dir / "trajectories" / "pid.csv").is_file()
    both = rrd.read(out_dir / "recording.rrd")
    assert tomllib.loads(both.static["meta/scenario"])["plant"]["coefficient"] == 0.11
    rec_l1, rep_l1 = both.series["recorded/paper/pid/l1"][1], both.series["paper/pid/l1"][1]
    assert len(rec_l1) == len(rep_l1) and not np.array_equal(rec_l1, rep_l1)


def test_video_and_bad_paper_recordings_exit_2(paper_run, tmp_path, capsys):
    code, _, err = run_cli(["replay", str(paper_run / "recording.rrd"), "--video", str(tmp_path / "v.mp4")],
                           capsys)
    assert code == 2 and "--video does not apply" in err and "paper recording" in err
    assert not (tmp_path / "v.mp4").exists()
    cases = [({"format": 99, "kind": "paper"}, "seed = 1\n", "format 99 (paper)"),
             ({"format": recording.FORMAT, "kind": "paper"}, None, "no embedded scenario"),
             ({"format": recording.FORMAT, "kind": "paper"}, "[plant]\nbogus = 1\n", "bogus")]
    for i, (versions, text, message) in enumerate(cases):
        path = tmp_path / f"bad{i}.rrd"
        rec = rr.RecordingStream("someone_else")
        rec.save(str(path))
        rec.log("meta/versions", rr.TextDocument(json.dumps(versions)), static=True)
        if text is not None:
            rec.log("meta/scenario", rr.TextDocument(text), static=True)
        rec.flush()
        del rec
        code, _, err = run_cli(["replay", str(path)], capsys)
        assert code == 2 and message in err and "Traceback" not in err, (versions, err)


def test_the_golden_paper_recording_replays():
    assert rrd.read(GOLDEN_PAPER).versions["kind"] == "paper"
    report = replay.replay(GOLDEN_PAPER, tol=GOLDEN_TOL)
    first = report.first_divergence
    assert first is None, (f"{GOLDEN_PAPER.name}: {first.variable} moved at t = {first.first_t:.3f} s "
                           f"(recorded {first.recorded:.9g}, replayed {first.replayed:.9g}); if the change "
                           "is meant to move trajectories: auv-mj replay --update-golden --only paper_example")
    assert report.kind == "paper" and len(report.deviations) >= 3 * len(recording.SERIES)


def test_a_changed_backstepping_gain_fails_the_golden_replay_naming_the_variable(monkeypatch):
    from auv_mj.control import backstepping
    original = backstepping.Backstepping.__init__

    def edited(self, *args, **kwargs):     # as if the z1 gain H b1 had been mistyped by 1 %
        original(self, *args, **kwargs)
        self._k1 = self._k1 * 1.01

    monkeypatch.setattr(backstepping.Backstepping, "__init__", edited)
    report = replay.replay(GOLDEN_PAPER, tol=GOLDEN_TOL)
    first = report.first_divergence
    assert first is not None and first.first_t == pytest.approx(0.01)      # the first logged step
    ctrl, col = first.variable.split("/")
    assert ctrl in ("probability_gain", "backstepping") and col in recording.SERIES, first
    # the PID does not use the backstepping law: its series and metrics stay within tolerance
    assert all(d.abs_dev <= GOLDEN_TOL for d in report.deviations if d.variable.startswith("pid/"))
