"""`auv-mj paper`: outputs, the claims table regenerating from them, and bad input."""

import csv
import json
import subprocess
import sys

import pytest

from auv_mj.cli import main
from auv_mj.paper.claims import claims, claims_markdown, load_run
from auv_mj.paper.metrics import METRIC_KEYS

FIGURES = ["fig03_states_probability_gain.png", "fig04_observer_probability_gain.png",
           "fig05_probability_and_u.png", "fig06_states_backstepping.png",
           "fig07_observer_backstepping.png", "fig08_u_backstepping.png", "fig09_states_pid.png",
           "fig10_u_pid.png"]


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A 1 s run of the default scenario, started from a directory outside the repository."""
    work = tmp_path_factory.mktemp("cwd")
    out = work / "out"
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(work)
        code = main(["paper", "--out", str(out), "--quiet", "--set", "simulation.duration=1.0"])
    assert code == 0
    return out


def test_gains_json_matches_the_hand_check(short_run):
    g = json.loads((short_run / "gains.json").read_text())
    assert {"P", "lambda_max_P", "norm_P", "b1", "b2", "d20", "d21", "d22", "H_star",
            "H_star_paper_P", "H"} <= set(g)
    assert [[round(x, 3) for x in r] for r in g["P"]] == [[1.0, -0.5], [-0.5, 1.5]]
    rounded = (round(g["b2"], 3), round(g["H_star"], 3), round(g["H_star_paper_P"], 3))
    assert rounded == (19.032, 15.591, 9.403)
    assert g["H"] == 9.9609


def test_metrics_trajectories_and_figures_are_written(short_run):
    m = json.loads((short_run / "metrics.json").read_text())
    assert set(m) == {"probability_gain", "backstepping", "pid"}
    for name, values in m.items():
        assert set(METRIC_KEYS) <= set(values)
        with open(short_run / "trajectories" / f"{name}.csv") as fh:
            rows = list(csv.reader(fh))
        assert rows[0] == ["t", "l1", "l2", "l1_hat", "l2_hat", "u", "xi", "P"]
        assert len(rows) == 1 + 1001 and float(rows[-1][0]) == pytest.approx(1.0)
    assert m["backstepping"]["duty_cycle"] == pytest.approx(1.0, abs=1e-3)
    for f in FIGURES:
        assert (short_run / "figures" / f).read_bytes()[:4] == b"\x89PNG"


def test_claims_table_regenerates_from_the_run_files(short_run):
    run = load_run(short_run)
    assert (short_run / "claims.md").read_text() == claims_markdown(run)
    rows = claims(run)
    assert len(rows) >= 6
    peak = next(r for r in rows if r["claim"].startswith("Peak control effort about 200"))
    measured = run["metrics"]["probability_gain"]["peak_abs_u"]
    assert peak["holds"] is (100 <= measured <= 400)
    # the table follows the data: a different measured peak changes the verdict
    run["metrics"]["probability_gain"]["peak_abs_u"] = 150.0
    peak = next(r for r in claims(run) if r["claim"].startswith("Peak control effort about 200"))
    assert peak["holds"] is True and "150" in peak["measured"]


def test_monte_carlo_metrics_have_mean_std_and_interval(tmp_path):
    out = tmp_path / "mc"
    assert main(["paper", "--out", str(out), "--quiet", "--runs", "3", "--seed", "4",
                 "--set", "simulation.duration=0.3", "--noise-scale", "0.5"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    s = m["pid"]["iae"]
    assert s["n"] == 3 and s["std"] > 0 and s["ci95_mean"][0] < s["mean"] < s["ci95_mean"][1]
    info = json.loads((out / "run.json").read_text())
    assert (info["runs"], info["seed"], info["noise_scale"]) == (3, 4, 0.5)
    assert "median" in (out / "claims.md").read_text()


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "auv_mj.cli", "paper", *args],
                          capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("body,key", [("[observer]\nHh = 3.0\n", "observer.Hh"),
                                      ("[observer]\nH = \"high\"\n", "observer.H"),
                                      ("[probability_gain]\nP1 = 0.9\nP2 = 0.1\n", "probability_gain.P1")])
def test_bad_scenario_key_exits_2_naming_file_and_key(tmp_path, body, key):
    bad = tmp_path / "bad.toml"
    bad.write_text(body)
    res = run_cli("--out", str(tmp_path / "o"), "--scenario", str(bad))
    assert res.returncode == 2
    assert str(bad) in res.stderr and key in res.stderr
    assert "Traceback" not in res.stderr


def test_bad_arguments_exit_2(tmp_path):
    res = run_cli("--out", str(tmp_path / "o"), "--noise-scale", "-1")
    assert res.returncode == 2 and "--noise-scale" in res.stderr and "Traceback" not in res.stderr
    assert main(["paper", "--out", str(tmp_path / "o"), "--scenario", str(tmp_path / "none.toml")]) == 2


def test_unknown_override_key_exits_2(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path / "o"), "--set", "simulation.stepsize=1"]) == 2
    assert "simulation.stepsize" in capsys.readouterr().err
