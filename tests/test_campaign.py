"""`auv-mj campaign`: parallel seeded runs, statistics and paired differences, resuming, failures
kept apart from the rest, and the Dask executor against a local cluster. Short runs only; no
timing is asserted (benchmarks/ measures speed)."""

import json
import math
import os
import time

import numpy as np
import pytest

from auv_mj import campaign, cli
from auv_mj.paths import SCENARIOS_DIR

SHORT = "duration=3.0"


def _cli(args, capsys):
    code = cli.main(args)
    out, err = capsys.readouterr()
    return code, out, err


def _metrics(path):
    return json.loads((path / "metrics.json").read_text())


def _column(path, name):
    header = (path / "trajectory.csv").read_text().splitlines()[0].split(",")
    return np.loadtxt(path / "trajectory.csv", delimiter=",", skiprows=1)[:, header.index(name)]


def test_two_scenarios_two_seeds_two_workers(tmp_path, capsys):
    out = tmp_path / "c"
    code, stdout, _ = _cli(["campaign", "station_keeping", "station_keeping_pid", "--seeds", "2",
                            "--workers", "2", "--out", str(out), "--set", SHORT], capsys)
    assert code == 0, stdout
    assert "summary.md" in stdout
    for name in ("station_keeping", "station_keeping_pid"):
        for k in (1, 2):
            d = out / name / f"seed_{k}"
            assert _metrics(d)["diverged"] is None
            assert not (d / "recording.rrd").exists() and not (d / "figures").exists()   # off by default
    # the seed replaces the file's: same seed, same current whatever the controller; another seed, another
    cx = {(n, k): _column(out / n / f"seed_{k}", "cx") for n in ("station_keeping", "station_keeping_pid") for k in (1, 2)}
    assert np.array_equal(cx["station_keeping", 1], cx["station_keeping_pid", 1])
    assert not np.array_equal(cx["station_keeping", 1], cx["station_keeping", 2])
    assert not [p for p in out.rglob(".*partial*")]

    s = json.loads((out / "summary.json").read_text())
    assert s["seeds"] == [1, 2] and s["scenarios"] == ["station_keeping", "station_keeping_pid"]
    assert s["failures"] == [] and s["executed"] == 4 and s["skipped"] == 0
    for name in s["scenarios"]:
        ps = s["per_scenario"][name]
        assert ps["n_ok"] == 2
        e = [_metrics(out / name / f"seed_{k}")["thrust_energy"] for k in (1, 2)]
        d = ps["metrics"]["thrust_energy"]
        assert d["n"] == 2 and d["mean"] == pytest.approx(np.mean(e))
        assert d["std"] == pytest.approx(np.std(e, ddof=1))
        half = 12.706204736174707 * d["std"] / math.sqrt(2)          # t(0.975, 1)
        assert d["ci95"] == pytest.approx([d["mean"] - half, d["mean"] + half])
        settled = [_metrics(out / name / f"seed_{k}")["settled"] for k in (1, 2)]
        assert ps["metrics"]["settled"]["n"] == 2                      # booleans as 0/1: the fraction
        assert ps["metrics"]["settled"]["mean"] == sum(settled) / 2
    (pair,) = s["paired"]
    assert (pair["a"], pair["b"]) == ("station_keeping", "station_keeping_pid")
    d = pair["metrics"]["rms_position_error_m"]
    diffs = [_metrics(out / "station_keeping" / f"seed_{k}")["rms_position_error_m"]
             - _metrics(out / "station_keeping_pid" / f"seed_{k}")["rms_position_error_m"] for k in (1, 2)]
    assert d["n"] == 2 and d["seeds"] == [1, 2] and d["mean"] == pytest.approx(np.mean(diffs))
    md = (out / "summary.md").read_text()
    for text in ("## station_keeping\n", "## station_keeping_pid\n", "## station_keeping - station_keeping_pid",
                 "| thrust_energy | 2 |", "Student-t"):
        assert text in md, text


def test_rerun_skips_finished_seeds_and_redoes_incomplete_ones(tmp_path, capsys):
    out = tmp_path / "c"
    args = ["campaign", "station_keeping", "--seeds", "2", "--workers", "1", "--out", str(out),
            "--set", SHORT, "--quiet"]
    assert _cli(args, capsys)[0] == 0
    m1, m2 = (out / "station_keeping" / f"seed_{k}" / "metrics.json" for k in (1, 2))
    before = m1.stat().st_mtime_ns, m2.stat().st_mtime_ns
    assert _cli(args, capsys)[0] == 0
    s = json.loads((out / "summary.json").read_text())
    assert (s["executed"], s["skipped"]) == (0, 2)
    assert (m1.stat().st_mtime_ns, m2.stat().st_mtime_ns) == before
    assert s["per_scenario"]["station_keeping"]["n_ok"] == 2          # skipped runs still counted

    m2.write_text('{"rms_position_error_m": 1.0')                     # a truncated metrics.json
    assert _cli(args[:3] + ["3"] + args[4:], capsys)[0] == 0          # and one more seed
    s = json.loads((out / "summary.json").read_text())
    assert (s["executed"], s["skipped"]) == (2, 1)
    assert m1.stat().st_mtime_ns == before[0] and campaign.read_metrics(m2.parent) is not None

    # the stored runs are of another scenario: refuse rather than mix them up
    code, _, err = _cli(args[:-3] + ["--set", "duration=2.0", "--quiet"], capsys)
    assert code == 2 and "duration differs" in err and "--redo" in err

    # ... or were made by another build of the code
    m = json.loads(m1.read_text())
    m1.write_text(json.dumps({**m, "auv_mj_build": "0123456789ab"}))
    code, _, err = _cli(args, capsys)
    assert code == 2 and "another build of auv_mj" in err and "--redo" in err


def _flaky(job):
    """A worker that raises for one run (module level: pickled by reference into the workers)."""
    if job.name == "station_keeping" and job.seed == 2:
        raise RuntimeError("injected failure")
    return campaign.run_job(job)


def test_failed_and_diverged_runs_are_reported_and_the_others_kept(tmp_path):
    text = (SCENARIOS_DIR / "station_keeping.toml").read_text()
    diverging = tmp_path / "runaway.toml"      # any speed above 1 um/s counts as divergence
    diverging.write_text(text.replace("[initial]", "[output]\nmax_speed = 1e-6\n\n[initial]"))
    out = tmp_path / "c"
    res = campaign.run(["station_keeping", str(diverging)], [1, 2], out, workers=2, overrides=[SHORT],
                       worker=_flaky)
    s = res.summary
    got = {(f["scenario"], f["seed"]): f for f in s["failures"]}
    assert set(got) == {("station_keeping", 2), ("runaway", 1), ("runaway", 2)}
    assert got["station_keeping", 2]["status"] == "failed"
    assert "injected failure" in got["station_keeping", 2]["reason"]
    assert got["runaway", 1]["status"] == "diverged" and "max_speed" in got["runaway", 1]["reason"]
    assert "RuntimeError: injected failure" in (out / "station_keeping" / "seed_2" / "error.txt").read_text()
    ps = s["per_scenario"]["station_keeping"]
    assert (ps["n_ok"], ps["n_failed"]) == (1, 1)
    assert ps["metrics"]["thrust_energy"]["mean"] == _metrics(out / "station_keeping" / "seed_1")["thrust_energy"]
    assert s["per_scenario"]["runaway"]["n_diverged"] == 2
    assert (out / "runaway" / "seed_1" / "trajectory.csv").is_file()  # partial outputs kept
    assert "| station_keeping | 2 | failed |" in (out / "summary.md").read_text()

    # rerun with a working worker: only the failed run is redone (diverged runs are complete)
    res = campaign.run(["station_keeping", str(diverging)], [1, 2], out, workers=1, overrides=[SHORT])
    assert [(o.name, o.seed, o.status) for o in res.executed] == [("station_keeping", 2, "ok")]
    assert res.skipped == 3 and not (out / "station_keeping" / "seed_2" / "error.txt").exists()


def _dying(job):
    """A worker whose process dies outright on one run, as on a segfault."""
    if job.seed == 2:
        os._exit(70)
    return campaign.run_job(job)


def test_a_worker_process_that_dies_takes_only_its_own_run_down(tmp_path):
    res = campaign.run(["station_keeping"], [1, 2, 3], tmp_path, workers=2, overrides=[SHORT], worker=_dying)
    status = {o.seed: o.status for o in res.executed}
    assert status == {1: "ok", 2: "failed", 3: "ok"}
    (f,) = res.summary["failures"]
    assert f["seed"] == 2 and "BrokenProcessPool" in f["reason"]
    assert res.summary["per_scenario"]["station_keeping"]["n_ok"] == 2


def _sleep(seconds):
    time.sleep(seconds)


def test_stopping_the_pool_leaves_no_executor_thread_to_race_the_exit():
    # the executor's manager thread closes its wakeup pipe when it sees the workers killed;
    # still running at interpreter exit, it races the exit hook that writes to that pipe
    # ("OSError: Bad file descriptor" after an interrupt, seen in CI)
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    pool = ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn"))
    futures = [pool.submit(_sleep, 60) for _ in range(3)]
    deadline = time.monotonic() + 60
    while not all(f.running() for f in futures[:2]):
        assert time.monotonic() < deadline
        time.sleep(0.05)
    manager, procs = pool._executor_manager_thread, list(pool._processes.values())
    campaign._stop_pool(pool)
    assert not manager.is_alive()
    assert not any(p.is_alive() for p in procs)


def test_a_run_that_raises_inside_the_worker_becomes_a_failed_outcome(tmp_path):
    (job,) = campaign.plan(["station_keeping"], [1], tmp_path, [SHORT])
    job.scenario["output"]["log_rate"] = 7.0          # not a whole number of steps: raises in the runner
    o = campaign.run_job(job)
    assert o.status == "failed" and "log_rate" in o.reason and "Traceback" in o.traceback
    assert not (tmp_path / "station_keeping" / "seed_1").exists()


def test_statistics_against_a_hand_computation():
    def ok(**m):
        return {"status": "ok", "metrics": m}

    runs = {
        "A": {1: ok(E=10.0, settled=True, ts=None), 2: ok(E=12.0, settled=False, ts=3.0),
              3: ok(E=14.0, settled=True, ts=5.0), 4: ok(E=20.0, settled=True, ts=1.0)},
        "B": {1: ok(E=8.0), 2: ok(E=11.0), 3: ok(E=11.0),
              4: {"status": "diverged", "reason": "runaway", "metrics": {"E": 99.0}},
              5: {"status": "failed", "reason": "boom", "metrics": None}},
    }
    s = campaign.summarize(runs)
    a = s["per_scenario"]["A"]["metrics"]
    # A: E = 10, 12, 14, 20: mean 14, s^2 = (16 + 4 + 0 + 36) / 3; t(0.975, 3) = 3.182446305284263
    assert a["E"]["mean"] == pytest.approx(14.0)
    assert a["E"]["std"] == pytest.approx(math.sqrt(56 / 3))
    half = 3.182446305284263 * math.sqrt(56 / 3) / 2
    assert a["E"]["ci95"] == pytest.approx([14 - half, 14 + half])
    assert a["settled"]["mean"] == pytest.approx(0.75)
    assert a["ts"]["n"] == 3 and a["ts"]["mean"] == pytest.approx(3.0)        # the null left out
    b = s["per_scenario"]["B"]
    assert (b["n_ok"], b["n_diverged"], b["n_failed"]) == (3, 1, 1)
    assert b["metrics"]["E"]["mean"] == pytest.approx(10.0)                   # the diverged 99 left out
    assert b["metrics"]["settled"]["n"] == 0
    # paired A - B on seeds 1..3 only: d = 2, 1, 3 -> mean 2, s = 1; t(0.975, 2) = 4.302652729911275
    (pr,) = s["paired"]
    d = pr["metrics"]["E"]
    assert d["seeds"] == [1, 2, 3] and d["n"] == 3
    assert d["mean"] == pytest.approx(2.0) and d["std"] == pytest.approx(1.0)
    half = 4.302652729911275 / math.sqrt(3)
    assert d["ci95"] == pytest.approx([2 - half, 2 + half])
    # two-sided p of t = 2 sqrt(3) with 2 dof, closed form: 1 - t / sqrt(2 + t^2)
    tstat = 2 * math.sqrt(3)
    assert d["p"] == pytest.approx(1 - tstat / math.sqrt(2 + tstat ** 2))
    assert d["relative"] == pytest.approx(2.0 / 10.0)
    assert {(f["scenario"], f["seed"], f["status"]) for f in s["failures"]} == {("B", 4, "diverged"), ("B", 5, "failed")}
    # the markdown marks an interval that excludes 0 and leaves one that does not unmarked
    md = campaign.markdown(s)
    assert "| E | 3 | 2 | [" in md                                            # crosses 0: no star
    runs["B"] = {k: ok(E=runs["A"][k]["metrics"]["E"] - 5.0 - 0.1 * k) for k in (1, 2, 3)}
    assert "| E | 3 | 5.2 * |" in campaign.markdown(campaign.summarize(runs))


def test_dask_executor_against_a_local_cluster(tmp_path, capsys):
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "c"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  dashboard_address=None) as cluster:
        code, stdout, err = _cli(["campaign", "station_keeping", "--seeds", "2", "--out", str(out),
                                  "--set", SHORT, "--executor", "dask", "--address", cluster.scheduler_address],
                                 capsys)
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["executor"] == "dask" and s["per_scenario"]["station_keeping"]["n_ok"] == 2
    # the files came back from the workers; the run is the one the local executor makes, bit for bit
    (job,) = campaign.plan(["station_keeping"], [2], tmp_path / "local", [SHORT])
    assert campaign.run_job(job).status == "ok"
    a = (out / "station_keeping" / "seed_2" / "trajectory.csv").read_bytes()
    assert a == (tmp_path / "local" / "station_keeping" / "seed_2" / "trajectory.csv").read_bytes()


def test_bad_arguments_are_reported_without_a_traceback(tmp_path, capsys):
    base = ["campaign", "station_keeping", "--out", str(tmp_path / "c"), "--quiet"]
    code, _, err = _cli(base + ["--seeds", "0"], capsys)
    assert code == 2 and "--seeds" in err
    code, _, err = _cli(base + ["--address", "tcp://127.0.0.1:1"], capsys)
    assert code == 2 and "--executor dask" in err
    code, _, err = _cli(base + ["--set", "controller.nope=1"], capsys)
    assert code == 2 and "controller.nope" in err
    code, _, err = _cli(["campaign", "station_keeping", str(SCENARIOS_DIR / "station_keeping.toml"),
                         "--out", str(tmp_path / "c")], capsys)
    assert code == 2 and "share the name" in err
    assert not os.path.exists(tmp_path / "c" / "summary.json")
